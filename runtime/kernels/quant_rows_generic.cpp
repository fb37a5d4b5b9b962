// Per-token u8 quantization, scalar. The vector versions must give the same bytes, so every
// step is one f32 operation with round-half-to-even (the formula is in gemm.h).
#include <cmath>

#include "gemm_kernels.h"

namespace ffvo {
namespace gemm_detail {

void quant_rows_generic(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                        const QuantizedRows* out) {
  const int64_t kp = quant_k_padded(k);
  for (int64_t m = m0; m < m1; ++m) {
    const float* xr = x + m * ld;
    float lo = 0.0f, hi = 0.0f;
    for (int64_t i = 0; i < k; ++i) {
      lo = xr[i] < lo ? xr[i] : lo;
      hi = xr[i] > hi ? xr[i] : hi;
    }
    const float scale = hi > lo ? (hi - lo) / 255.0f : 1.0f;
    const float inv = 1.0f / scale;
    float zf = std::nearbyint(-lo * inv);
    zf = zf < 0.0f ? 0.0f : (zf > 255.0f ? 255.0f : zf);
    const int32_t zero = int32_t(zf);
    uint8_t* q = out->q + m * out->ld;
    for (int64_t i = 0; i < k; ++i) {
      int32_t v = int32_t(std::nearbyint(xr[i] * inv)) + zero;
      q[i] = uint8_t(v < 0 ? 0 : (v > 255 ? 255 : v));
    }
    for (int64_t i = k; i < kp; ++i) q[i] = uint8_t(zero);
    out->scale[m] = scale;
    out->zero[m] = zero;
  }
}

}  // namespace gemm_detail
}  // namespace ffvo
