// INT8 flash attention at the Vnni level: q.k^T on vpdpbusd (attn_int8qk_avx512.h: 16
// vpdpbusd per key and query vector where the f32 kernel runs 64 FMAs at head_dim 64); the
// softmax, P and the value pass are the f32 kernel's (Avx512F32Ops: 64-key blocks, lazy
// base-2 softmax, four query tiles per pass).
#include "vmath_avx512.h"  // first: it sets the diagnostics for the intrinsics

#include "attn_int8qk_avx512.h"
#include "attn_ops_avx512.h"

namespace ffvo {
namespace kern {

void attn_flash_int8_vnni(const AttentionArgs& a, const Int8QkView& qk, ThreadPool* pool) {
  run_int8qk<F32Kernels<Avx512F32Ops>>(a, qk, pool);
}

}  // namespace kern
}  // namespace ffvo
