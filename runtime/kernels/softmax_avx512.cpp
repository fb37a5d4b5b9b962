// AVX-512 softmax row: max, exp and sum, normalise (three passes over an L1-resident row).
#include "vmath_avx512.h"  // first: it sets the diagnostics for the intrinsics

#include <math.h>

#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

void softmax_avx512(float* x, int64_t n) {
  __m512 vmax = _mm512_set1_ps(-INFINITY);
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    vmax = _mm512_mask_max_ps(vmax, m, vmax, _mm512_maskz_loadu_ps(m, x + j));
  }
  const __m512 mx = _mm512_set1_ps(v512::hmax(vmax));
  __m512 vsum = _mm512_setzero_ps();
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    __m512 e = v512::exp_ps(_mm512_sub_ps(_mm512_maskz_loadu_ps(m, x + j), mx));
    e = _mm512_maskz_mov_ps(m, e);
    vsum = _mm512_add_ps(vsum, e);
    _mm512_mask_storeu_ps(x + j, m, e);
  }
  const __m512 inv = _mm512_set1_ps(1.0f / v512::hsum(vsum));
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    _mm512_mask_storeu_ps(x + j, m, _mm512_mul_ps(_mm512_maskz_loadu_ps(m, x + j), inv));
  }
}

}  // namespace kern
}  // namespace ffvo
