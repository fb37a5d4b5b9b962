// Picks the row-kernel table for the active ISA level. The avx2 level uses the generic rows:
// they are memory-bound and the compiler's SSE2 code of the generic loops is close to the
// bandwidth there; only AVX-512 (the target machines) gets hand-written rows.
#include "ffvo/runtime/cpu.h"
#include "kernels_neon.h"
#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

#if defined(__x86_64__) || defined(_M_X64)
const RowKernels kRowKernelsAvx512 = {
    "avx512",     layer_norm_avx512, quantize_avx512, layer_norm_quantize_avx512,
    gelu_avx512,  relu_avx512,       softmax_avx512,  add_scaled_avx512,
    add_avx512,
};
#endif

const RowKernels& row_kernels() {
#if defined(__x86_64__) || defined(_M_X64)
  if (active_isa() >= Isa::Avx512) return kRowKernelsAvx512;
#endif
#if defined(__aarch64__)
  if (active_isa() >= Isa::Neon) return row_kernels_neon();
#endif
  return kRowKernelsGeneric;
}

}  // namespace kern
}  // namespace ffvo
