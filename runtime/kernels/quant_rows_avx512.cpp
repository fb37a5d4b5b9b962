// Per-token u8 quantization with AVX-512; the same bytes as quant_rows_generic.cpp (min/max
// are exact, and each value takes one f32 multiply and a round-half-to-even conversion).
// GCC 12 warns inside its own AVX-512 intrinsic headers (the `__Y = __Y` idiom, GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include <math.h>

#include "gemm_kernels.h"

namespace ffvo {
namespace gemm_detail {

void quant_rows_avx512(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                       const QuantizedRows* out) {
  const int64_t kp = quant_k_padded(k);
  for (int64_t m = m0; m < m1; ++m) {
    const float* xr = x + m * ld;
    __m512 vlo = _mm512_setzero_ps(), vhi = _mm512_setzero_ps();
    for (int64_t i = 0; i < k; i += 16) {
      const int64_t left = k - i;
      const __mmask16 mask = left >= 16 ? __mmask16(0xffff) : __mmask16((1u << left) - 1);
      const __m512 v = _mm512_maskz_loadu_ps(mask, xr + i);  // masked lanes read 0: harmless
      vlo = _mm512_min_ps(vlo, v);
      vhi = _mm512_max_ps(vhi, v);
    }
    const float lo = _mm512_reduce_min_ps(vlo), hi = _mm512_reduce_max_ps(vhi);
    const float scale = hi > lo ? (hi - lo) / 255.0f : 1.0f;
    const float inv = 1.0f / scale;
    float zf = nearbyintf(-lo * inv);
    zf = zf < 0.0f ? 0.0f : (zf > 255.0f ? 255.0f : zf);
    const int32_t zero = int32_t(zf);
    const __m512 vinv = _mm512_set1_ps(inv);
    const __m512i vzero = _mm512_set1_epi32(zero);
    uint8_t* q = out->q + m * out->ld;
    for (int64_t i = 0; i < k; i += 16) {
      const int64_t left = k - i;
      const __mmask16 mask = left >= 16 ? __mmask16(0xffff) : __mmask16((1u << left) - 1);
      const __m512 v = _mm512_maskz_loadu_ps(mask, xr + i);
      __m512i qi = _mm512_add_epi32(_mm512_cvtps_epi32(_mm512_mul_ps(v, vinv)), vzero);
      qi = _mm512_min_epi32(_mm512_max_epi32(qi, _mm512_setzero_si512()), _mm512_set1_epi32(255));
      _mm_mask_storeu_epi8(q + i, mask, _mm512_cvtepi32_epi8(qi));
    }
    for (int64_t i = k; i < kp; ++i) q[i] = uint8_t(zero);
    out->scale[m] = scale;
    out->zero[m] = zero;
  }
}

}  // namespace gemm_detail
}  // namespace ffvo
