// INT8 flash attention at the Bf16 level: q.k^T on vpdpbusd (attn_int8qk_avx512.h), p.v on
// vdpbf16ps (attn_bf16_kernels_avx512.h: P and V rounded to bf16, as the BF16 precision),
// with the f32 kernel's 64-key blocks and lazy base-2 softmax (Avx512F32Ops). Both products
// then run at twice (p.v) and four times (q.k^T) the f32 FMA's elements per instruction.
#include "vmath_avx512.h"  // first: it sets the diagnostics for the intrinsics

#include "attn_bf16_kernels_avx512.h"
#include "attn_int8qk_avx512.h"

namespace ffvo {
namespace kern {

void attn_flash_int8_bf16(const AttentionArgs& a, const Int8QkView& qk, ThreadPool* pool) {
  run_int8qk<Bf16KernelsT<Avx512F32Ops>>(a, qk, pool);
}

}  // namespace kern
}  // namespace ffvo
