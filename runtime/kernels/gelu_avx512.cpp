// AVX-512 element-wise rows: GELU (erf form, see vmath_avx512.h for its accuracy), ReLU and the
// residual / LayerScale adds.
#include "vmath_avx512.h"  // first: it sets the diagnostics for the intrinsics

#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

void gelu_avx512(float* x, int64_t n) {
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    _mm512_mask_storeu_ps(x + j, m, v512::gelu_ps(_mm512_maskz_loadu_ps(m, x + j)));
  }
}

void relu_avx512(float* x, int64_t n) {
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    _mm512_mask_storeu_ps(x + j, m, _mm512_max_ps(_mm512_maskz_loadu_ps(m, x + j),
                                                  _mm512_setzero_ps()));
  }
}

void add_scaled_avx512(float* y, const float* x, int64_t n, const float* gamma) {
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    __m512 v = _mm512_maskz_loadu_ps(m, x + j);
    if (gamma) v = _mm512_mul_ps(v, _mm512_maskz_loadu_ps(m, gamma + j));
    _mm512_mask_storeu_ps(y + j, m, _mm512_add_ps(_mm512_maskz_loadu_ps(m, y + j), v));
  }
}

void add_avx512(const float* a, const float* b, float* y, int64_t n) {
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    _mm512_mask_storeu_ps(y + j, m, _mm512_add_ps(_mm512_maskz_loadu_ps(m, a + j),
                                                  _mm512_maskz_loadu_ps(m, b + j)));
  }
}

}  // namespace kern
}  // namespace ffvo
