// AVX-512 vector math shared by the *_avx512.cpp / *_bf16.cpp kernels (include only from files
// compiled with AVX-512 flags). Accuracy (tests/runtime/test_ops.cpp): exp ~2 ulp; GELU error
// <= 1.1e-7 |x|, and <= 4e-7 relative in the negative tail (x < -1).
#pragma once
// GCC 12 warns "'__Y' may be used uninitialized" inside its own AVX-512 intrinsics headers (the
// _mm512_undefined_ps() pass-through of unmasked ops, GCC bug 105593). It is a false positive;
// silence it for these kernel files, which therefore include this header before anything else.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>

namespace ffvo {
namespace v512 {

// e^x. Cody-Waite reduction x = n ln2 + r, |r| <= ln2/2, degree-7 Taylor (error 5e-9), then
// scalef (exact 2^n, gradual underflow). x below -87.34 (and -inf) gives 0; above 88.72 clamps.
static inline __m512 exp_ps(__m512 x) {
  const __m512 lo = _mm512_set1_ps(-87.33654f), hi = _mm512_set1_ps(88.72283f);
  const __mmask16 keep = _mm512_cmp_ps_mask(x, lo, _CMP_GE_OQ);
  x = _mm512_min_ps(x, hi);
  x = _mm512_max_ps(x, lo);
  const __m512 n = _mm512_roundscale_ps(_mm512_mul_ps(x, _mm512_set1_ps(1.44269504088896341f)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693145751953125f), x);
  r = _mm512_fnmadd_ps(n, _mm512_set1_ps(1.428606765330187045e-06f), r);
  __m512 p = _mm512_set1_ps(1.0f / 5040);
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 720));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 120));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 24));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 6));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(0.5f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  return _mm512_maskz_mov_ps(keep, _mm512_scalef_ps(p, n));
}

// 2^x for x <= 127 (the lazy softmax of attn_flash_driver.h): the same rounding, degree-5
// polynomial (relative error 2.4e-7, p(0) = 1) and exponent-bit add as v256::exp2_ps, so both
// ISA levels give the same values. x is clamped at -126 (result ~2^-126, not 0: below rounding
// in a softmax sum that holds a term >= 1); exp2z_ps gives exactly 0 for x < -126 (masked).
static inline __m512 exp2_ps(__m512 x) {
  const __m512 magic = _mm512_set1_ps(12582912.0f);  // 1.5 * 2^23: x + magic rounds x
  x = _mm512_max_ps(x, _mm512_set1_ps(-126.0f));
  const __m512 t = _mm512_add_ps(x, magic);
  const __m512 f = _mm512_sub_ps(x, _mm512_sub_ps(t, magic));
  __m512 p = _mm512_set1_ps(1.327647129073739e-03f);
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(9.675540961325169e-03f));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(5.550713092088699e-02f));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(2.402212023735046e-01f));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(6.931469440460205e-01f));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(1.0f));
  // t's bits are 0x4B400000 + n; shifted left by 23 they leave n << 23 (the rest wraps out),
  // which added to p's bits multiplies p by 2^n (p in [0.7, 1.42], n >= -126: no wrap).
  const __m512i e = _mm512_slli_epi32(_mm512_castps_si512(t), 23);
  return _mm512_castsi512_ps(_mm512_add_epi32(_mm512_castps_si512(p), e));
}

static inline __m512 exp2z_ps(__m512 x) {
  const __mmask16 keep = _mm512_cmp_ps_mask(x, _mm512_set1_ps(-126.0f), _CMP_GE_OQ);
  return _mm512_maskz_mov_ps(keep, exp2_ps(x));
}

// GELU(x) = 0.5 x (1 + erf(x/sqrt2)). |x/sqrt2| < 0.5: odd Taylor series of erf (abs error
// 1e-11). Otherwise through erfc(z) = t exp(-z^2 - 1.26551223 + t P(t)), t = 1/(1 + z/2)
// (Numerical Recipes' Chebyshev fit, relative error 1.2e-7 for z >= 0), so the negative tail
// 0.5 x erfc(|z|) keeps its relative accuracy instead of cancelling in 1 + erf.
static inline __m512 gelu_ps(__m512 x) {
  const __m512 u = _mm512_mul_ps(x, _mm512_set1_ps(0.70710678118654752f));
  const __m512 u2 = _mm512_mul_ps(u, u);
  // erf(u) = 2/sqrt(pi) * u * sum (-1)^n u^2n / (n! (2n+1))
  __m512 s = _mm512_set1_ps(-1.0f / 75600);
  s = _mm512_fmadd_ps(s, u2, _mm512_set1_ps(1.0f / 9360));
  s = _mm512_fmadd_ps(s, u2, _mm512_set1_ps(-1.0f / 1320));
  s = _mm512_fmadd_ps(s, u2, _mm512_set1_ps(1.0f / 216));
  s = _mm512_fmadd_ps(s, u2, _mm512_set1_ps(-1.0f / 42));
  s = _mm512_fmadd_ps(s, u2, _mm512_set1_ps(1.0f / 10));
  s = _mm512_fmadd_ps(s, u2, _mm512_set1_ps(-1.0f / 3));
  s = _mm512_fmadd_ps(s, u2, _mm512_set1_ps(1.0f));
  const __m512 erf_small = _mm512_mul_ps(_mm512_mul_ps(u, s), _mm512_set1_ps(1.12837916709551257f));
  const __m512 half_x = _mm512_mul_ps(x, _mm512_set1_ps(0.5f));
  const __m512 g_small = _mm512_fmadd_ps(half_x, erf_small, half_x);

  const __m512 z = _mm512_abs_ps(u);
  const __m512 t = _mm512_div_ps(_mm512_set1_ps(1.0f),
                                 _mm512_fmadd_ps(z, _mm512_set1_ps(0.5f), _mm512_set1_ps(1.0f)));
  __m512 p = _mm512_set1_ps(0.17087277f);
  p = _mm512_fmadd_ps(p, t, _mm512_set1_ps(-0.82215223f));
  p = _mm512_fmadd_ps(p, t, _mm512_set1_ps(1.48851587f));
  p = _mm512_fmadd_ps(p, t, _mm512_set1_ps(-1.13520398f));
  p = _mm512_fmadd_ps(p, t, _mm512_set1_ps(0.27886807f));
  p = _mm512_fmadd_ps(p, t, _mm512_set1_ps(-0.18628806f));
  p = _mm512_fmadd_ps(p, t, _mm512_set1_ps(0.09678418f));
  p = _mm512_fmadd_ps(p, t, _mm512_set1_ps(0.37409196f));
  p = _mm512_fmadd_ps(p, t, _mm512_set1_ps(1.00002368f));
  p = _mm512_fmadd_ps(p, t, _mm512_set1_ps(-1.26551223f));
  // exp(-x^2/2 + p) as exp(-hi/2) * exp(p - lo/2) with x^2 = hi + lo exactly (FMA residual):
  // folding -x^2/2 (up to ~40 here) into one argument would cost its rounding, ~2e-6 relative.
  const __m512 hi = _mm512_mul_ps(x, x);
  const __m512 lo = _mm512_fmsub_ps(x, x, hi);
  const __m512 e_hi = exp_ps(_mm512_mul_ps(hi, _mm512_set1_ps(-0.5f)));
  const __m512 e_lo = exp_ps(_mm512_fnmadd_ps(lo, _mm512_set1_ps(0.5f), p));
  const __m512 erfc_z = _mm512_mul_ps(t, _mm512_mul_ps(e_hi, e_lo));
  // x >= 0: x (1 - erfc/2); x < 0: x erfc/2.
  const __m512 half_erfc = _mm512_mul_ps(erfc_z, _mm512_set1_ps(0.5f));
  const __mmask16 neg = _mm512_cmp_ps_mask(x, _mm512_setzero_ps(), _CMP_LT_OQ);
  const __m512 factor = _mm512_mask_blend_ps(neg, _mm512_sub_ps(_mm512_set1_ps(1.0f), half_erfc),
                                             half_erfc);
  const __m512 g_large = _mm512_mul_ps(x, factor);
  const __mmask16 small = _mm512_cmp_ps_mask(z, _mm512_set1_ps(0.5f), _CMP_LT_OQ);
  return _mm512_mask_blend_ps(small, g_large, g_small);
}

static inline float hsum(__m512 v) { return _mm512_reduce_add_ps(v); }
static inline float hmax(__m512 v) { return _mm512_reduce_max_ps(v); }

// Mask of the first n (0..16) lanes.
static inline __mmask16 head_mask(int64_t n) {
  return n >= 16 ? __mmask16(0xffff) : __mmask16((1u << n) - 1u);
}

}  // namespace v512
}  // namespace ffvo
