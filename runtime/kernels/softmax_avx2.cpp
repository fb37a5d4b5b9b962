// AVX2 + FMA softmax row: max, exp and sum, normalise (three passes over an L1-resident row),
// as softmax_avx512.cpp with 8 lanes; the lane sums are added in double.
#include "vmath_avx2.h"

#include <math.h>

#include "rows_avx2.h"
#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

namespace {

using v256::hmax;
using v256::hsum_d;
using v256::tail_mask;

}  // namespace

void softmax_avx2(float* x, int64_t n) {
  const int64_t n8 = n & ~int64_t(7);
  const __m256i mt = tail_mask(n - n8);
  __m256 m0 = _mm256_set1_ps(-INFINITY), m1 = m0;
  int64_t j = 0;
  for (; j + 16 <= n; j += 16) {
    m0 = _mm256_max_ps(_mm256_loadu_ps(x + j), m0);
    m1 = _mm256_max_ps(_mm256_loadu_ps(x + j + 8), m1);
  }
  for (; j < n8; j += 8) m0 = _mm256_max_ps(_mm256_loadu_ps(x + j), m0);
  if (j < n) {
    const __m256 v = _mm256_blendv_ps(_mm256_set1_ps(-INFINITY), _mm256_maskload_ps(x + j, mt),
                                      _mm256_castsi256_ps(mt));
    m1 = _mm256_max_ps(v, m1);
  }
  const __m256 mx = _mm256_set1_ps(hmax(_mm256_max_ps(m0, m1)));
  __m256 s0 = _mm256_setzero_ps(), s1 = _mm256_setzero_ps();
  for (j = 0; j + 16 <= n; j += 16) {
    const __m256 e0 = v256::exp_ps(_mm256_sub_ps(_mm256_loadu_ps(x + j), mx));
    const __m256 e1 = v256::exp_ps(_mm256_sub_ps(_mm256_loadu_ps(x + j + 8), mx));
    _mm256_storeu_ps(x + j, e0);
    _mm256_storeu_ps(x + j + 8, e1);
    s0 = _mm256_add_ps(s0, e0);
    s1 = _mm256_add_ps(s1, e1);
  }
  for (; j < n8; j += 8) {
    const __m256 e = v256::exp_ps(_mm256_sub_ps(_mm256_loadu_ps(x + j), mx));
    _mm256_storeu_ps(x + j, e);
    s0 = _mm256_add_ps(s0, e);
  }
  if (j < n) {
    __m256 e = v256::exp_ps(_mm256_sub_ps(_mm256_maskload_ps(x + j, mt), mx));
    e = _mm256_and_ps(e, _mm256_castsi256_ps(mt));
    _mm256_maskstore_ps(x + j, mt, e);
    s1 = _mm256_add_ps(s1, e);
  }
  const __m256 inv = _mm256_set1_ps(float(1.0 / hsum_d(_mm256_add_ps(s0, s1))));
  for (j = 0; j < n8; j += 8) _mm256_storeu_ps(x + j, _mm256_mul_ps(_mm256_loadu_ps(x + j), inv));
  if (j < n) _mm256_maskstore_ps(x + j, mt, _mm256_mul_ps(_mm256_maskload_ps(x + j, mt), inv));
}

}  // namespace kern
}  // namespace ffvo
