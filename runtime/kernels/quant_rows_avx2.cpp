// Per-token u8 quantization with AVX2 (quant_avx2.h); the same bytes as quant_rows_generic.cpp,
// whose scale / zero-point steps it repeats.
#include "quant_avx2.h"

#include <math.h>

#include "gemm_kernels.h"

namespace ffvo {
namespace gemm_detail {

void quant_rows_avx2(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                     const QuantizedRows* out) {
  const int64_t kp = quant_k_padded(k);
  for (int64_t m = m0; m < m1; ++m) {
    const float* xr = x + m * ld;
    float lo, hi;
    v256::quant_range(xr, k, &lo, &hi);
    const float scale = hi > lo ? (hi - lo) / 255.0f : 1.0f;
    const float inv = 1.0f / scale;
    float zf = nearbyintf(-lo * inv);
    zf = zf < 0.0f ? 0.0f : (zf > 255.0f ? 255.0f : zf);
    const int32_t zero = int32_t(zf);
    v256::quant_bytes(xr, k, kp, inv, zero, out->q + m * out->ld);
    out->scale[m] = scale;
    out->zero[m] = zero;
  }
}

}  // namespace gemm_detail
}  // namespace ffvo
