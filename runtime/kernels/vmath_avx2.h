// AVX2 + FMA vector math for the *_avx2.cpp kernels (include only from files compiled with
// AVX2 flags). exp: same reduction and polynomial as vmath_avx512.h, 2^n built in the exponent
// bits (the argument is clamped so that n stays a normal exponent).
#pragma once
#include <immintrin.h>

namespace ffvo {
namespace v256 {

static inline __m256 exp_ps(__m256 x) {
  const __m256 lo = _mm256_set1_ps(-87.33654f), hi = _mm256_set1_ps(88.3762626647949f);
  const __m256 keep = _mm256_cmp_ps(x, lo, _CMP_GE_OQ);
  x = _mm256_max_ps(_mm256_min_ps(x, hi), lo);
  const __m256 n = _mm256_round_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504088896341f)),
                                   _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256 r = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693145751953125f), x);
  r = _mm256_fnmadd_ps(n, _mm256_set1_ps(1.428606765330187045e-06f), r);
  __m256 p = _mm256_set1_ps(1.0f / 5040);
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 720));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 120));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 24));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 6));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(0.5f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f));
  // n in [-126, 127]: 2^n = (n + 127) << 23.
  const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
  return _mm256_and_ps(_mm256_mul_ps(p, _mm256_castsi256_ps(e)), keep);
}

// 2^x for x <= 127, by rounding to n + f (|f| <= 1/2) and a degree-5 polynomial for 2^f fitted
// to relative error 2.4e-7 (p(0) = 1 exactly); 2^n is added into the exponent bits. x is clamped
// at -126 (the result is then ~2^-126, not 0): for softmax terms, where every sum holds a term
// >= 1, that is below rounding. exp2z_ps also gives exactly 0 for x < -126 (masked scores).
static inline __m256 exp2_ps(__m256 x) {
  const __m256 magic = _mm256_set1_ps(12582912.0f);  // 1.5 * 2^23: x + magic rounds x
  x = _mm256_max_ps(x, _mm256_set1_ps(-126.0f));
  const __m256 t = _mm256_add_ps(x, magic);
  const __m256 f = _mm256_sub_ps(x, _mm256_sub_ps(t, magic));
  __m256 p = _mm256_set1_ps(1.327647129073739e-03f);
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(9.675540961325169e-03f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(5.550713092088699e-02f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(2.402212023735046e-01f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(6.931469440460205e-01f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(1.0f));
  // t's bits are 0x4B400000 + n, and 0x4B400000 << 23 wraps to 0: the shift leaves n << 23,
  // which added to p's bits multiplies p by 2^n (p in [0.7, 1.42], n >= -126: no wrap).
  const __m256i e = _mm256_slli_epi32(_mm256_castps_si256(t), 23);
  return _mm256_castsi256_ps(_mm256_add_epi32(_mm256_castps_si256(p), e));
}

static inline __m256 exp2z_ps(__m256 x) {
  const __m256 keep = _mm256_cmp_ps(x, _mm256_set1_ps(-126.0f), _CMP_GE_OQ);
  return _mm256_and_ps(exp2_ps(x), keep);
}

}  // namespace v256
}  // namespace ffvo
