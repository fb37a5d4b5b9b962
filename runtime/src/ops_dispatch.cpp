// Picks the row-kernel table for the active ISA level: hand-written rows at avx2 (AVX2 + FMA,
// 8 lanes) and at avx512 and above; generic (scalar) otherwise. Every level's quantization
// gives the generic kernel's bytes (tests/runtime/test_ops.cpp).
#include "ffvo/runtime/cpu.h"
#include "kernels_neon.h"
#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

#if defined(__x86_64__) || defined(_M_X64)
const RowKernels kRowKernelsAvx2 = {
    "avx2",     layer_norm_avx2, quantize_avx2, layer_norm_quantize_avx2,
    gelu_avx2,  relu_avx2,       softmax_avx2,  add_scaled_avx2,
    add_avx2,
};

const RowKernels kRowKernelsAvx512 = {
    "avx512",     layer_norm_avx512, quantize_avx512, layer_norm_quantize_avx512,
    gelu_avx512,  relu_avx512,       softmax_avx512,  add_scaled_avx512,
    add_avx512,
};
#endif

const RowKernels& row_kernels() {
#if defined(__x86_64__) || defined(_M_X64)
  const Isa isa = active_isa();
  if (isa >= Isa::Avx512) return kRowKernelsAvx512;
  if (isa >= Isa::Avx2) return kRowKernelsAvx2;
#endif
#if defined(__aarch64__)
  if (active_isa() >= Isa::Neon) return row_kernels_neon();
#endif
  return kRowKernelsGeneric;
}

}  // namespace kern
}  // namespace ffvo
