// f32 flash attention on AVX-512: tiles of 64 queries (4 zmm), score microkernel 6 keys x 64
// queries (24 accumulators, one broadcast FMA per key element and query vector), value
// microkernel 6 head dims x 64 queries; key blocks, softmax and multi-tile passes as set by
// Avx512F32Ops (attn_ops_avx512.h).
#include "vmath_avx512.h"  // first: it sets the diagnostics for the intrinsics

#include "attn_flash_driver.h"
#include "attn_ops_avx512.h"
#include "attn_kernels.h"

namespace ffvo {
namespace kern {

void attn_flash_avx512(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool) {
  flash_run<F32Kernels<Avx512F32Ops>>(a, emulate_bf16, pool);
}

}  // namespace kern
}  // namespace ffvo
