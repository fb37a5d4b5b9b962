// AVX2 + FMA GELU row (erf form): the method and constants of v512::gelu_ps (vmath_avx512.h),
// 8 lanes, with v256::exp_ps. Same accuracy bounds (tests/runtime/test_ops.cpp GeluMatchesErf);
// exp_ps flushes results below 2^-126 to 0 (the AVX-512 one goes gradual), which only touches
// |GELU| < 1e-38 at x < -13.2.
#include "vmath_avx2.h"

#include "rows_avx2.h"
#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

namespace {

using v256::tail_mask;

// GELU(x) = 0.5 x (1 + erf(x/sqrt2)); see v512::gelu_ps for the two branches.
inline __m256 gelu_ps(__m256 x) {
  const __m256 u = _mm256_mul_ps(x, _mm256_set1_ps(0.70710678118654752f));
  const __m256 u2 = _mm256_mul_ps(u, u);
  __m256 s = _mm256_set1_ps(-1.0f / 75600);
  s = _mm256_fmadd_ps(s, u2, _mm256_set1_ps(1.0f / 9360));
  s = _mm256_fmadd_ps(s, u2, _mm256_set1_ps(-1.0f / 1320));
  s = _mm256_fmadd_ps(s, u2, _mm256_set1_ps(1.0f / 216));
  s = _mm256_fmadd_ps(s, u2, _mm256_set1_ps(-1.0f / 42));
  s = _mm256_fmadd_ps(s, u2, _mm256_set1_ps(1.0f / 10));
  s = _mm256_fmadd_ps(s, u2, _mm256_set1_ps(-1.0f / 3));
  s = _mm256_fmadd_ps(s, u2, _mm256_set1_ps(1.0f));
  const __m256 erf_small =
      _mm256_mul_ps(_mm256_mul_ps(u, s), _mm256_set1_ps(1.12837916709551257f));
  const __m256 half_x = _mm256_mul_ps(x, _mm256_set1_ps(0.5f));
  const __m256 g_small = _mm256_fmadd_ps(half_x, erf_small, half_x);

  const __m256 z = _mm256_and_ps(u, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)));
  const __m256 t = _mm256_div_ps(_mm256_set1_ps(1.0f),
                                 _mm256_fmadd_ps(z, _mm256_set1_ps(0.5f), _mm256_set1_ps(1.0f)));
  __m256 p = _mm256_set1_ps(0.17087277f);
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(-0.82215223f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(1.48851587f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(-1.13520398f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(0.27886807f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(-0.18628806f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(0.09678418f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(0.37409196f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(1.00002368f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(-1.26551223f));
  // exp(-x^2/2 + p) as exp(-hi/2) * exp(p - lo/2), x^2 = hi + lo exactly (FMA residual).
  const __m256 hi = _mm256_mul_ps(x, x);
  const __m256 lo = _mm256_fmsub_ps(x, x, hi);
  const __m256 e_hi = v256::exp_ps(_mm256_mul_ps(hi, _mm256_set1_ps(-0.5f)));
  const __m256 e_lo = v256::exp_ps(_mm256_fnmadd_ps(lo, _mm256_set1_ps(0.5f), p));
  const __m256 erfc_z = _mm256_mul_ps(t, _mm256_mul_ps(e_hi, e_lo));
  // x >= 0: x (1 - erfc/2); x < 0: x erfc/2.
  const __m256 half_erfc = _mm256_mul_ps(erfc_z, _mm256_set1_ps(0.5f));
  const __m256 neg = _mm256_cmp_ps(x, _mm256_setzero_ps(), _CMP_LT_OQ);
  const __m256 factor =
      _mm256_blendv_ps(_mm256_sub_ps(_mm256_set1_ps(1.0f), half_erfc), half_erfc, neg);
  const __m256 g_large = _mm256_mul_ps(x, factor);
  const __m256 small = _mm256_cmp_ps(z, _mm256_set1_ps(0.5f), _CMP_LT_OQ);
  return _mm256_blendv_ps(g_large, g_small, small);
}

}  // namespace

void gelu_avx2(float* x, int64_t n) {
  int64_t j = 0;
  for (; j + 8 <= n; j += 8) _mm256_storeu_ps(x + j, gelu_ps(_mm256_loadu_ps(x + j)));
  if (j < n) {
    const __m256i m = tail_mask(n - j);
    _mm256_maskstore_ps(x + j, m, gelu_ps(_mm256_maskload_ps(x + j, m)));
  }
}

}  // namespace kern
}  // namespace ffvo
