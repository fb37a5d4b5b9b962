// BF16 flash attention on vdpbf16ps (AVX512-BF16): the policy of attn_bf16_kernels_avx512.h
// over the AVX-512 operations, 64-query tiles and 128-key blocks.
#include "vmath_avx512.h"  // first: it sets the diagnostics for the intrinsics

#include "attn_bf16_kernels_avx512.h"
#include "attn_kernels.h"

namespace ffvo {
namespace kern {

void attn_flash_bf16(const AttentionArgs& a, ThreadPool* pool) {
  flash_run<Bf16KernelsT<Avx512F32Ops>>(a, false, pool);
}

}  // namespace kern
}  // namespace ffvo
