// Activations quantized per token (per row) at run time, the input of the int8 GEMM.
// Asymmetric u8 with a zero point: x ≈ scale * (q - zero). Post-GELU activations are skewed
// (min ≈ -0.17), so a zero point uses the u8 range fully; the GEMM folds zero * colsum(W)
// into its int32 correction, exactly as the +128 shift of a symmetric s8 scheme would be.
// K is padded with q = zero up to k_padded (a multiple of 4, for VNNI's 4-byte groups), so
// the padding contributes nothing.
#pragma once
#include <cstdint>

namespace ffvo {

struct QuantizedRows {
  uint8_t* q = nullptr;     // [m][ld], ld >= k_padded
  float* scale = nullptr;   // [m]
  int32_t* zero = nullptr;  // [m], in [0, 255]
  int64_t m = 0, k = 0, k_padded = 0, ld = 0;
};

// static: per-ISA kernel files use it too (runtime/kernels/isa_local.h).
static inline int64_t quant_k_padded(int64_t k) { return (k + 3) & ~int64_t(3); }

}  // namespace ffvo
