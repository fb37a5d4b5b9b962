// Internal: the aarch64 attention and row kernels (attn_flash_neon.cpp, rows_neon.cpp), picked
// by runtime/src/attention.cpp and runtime/src/ops_dispatch.cpp at the Neon level and above;
// attn_kernels.h and vmath_kernels.h declare the other levels'. (GEMM: gemm_kernels_neon.h.)
#pragma once
#include "ffvo/runtime/attention.h"
#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

#if defined(__aarch64__)
// f32 flash attention; emulate_bf16 rounds q, k, v and the probabilities to bf16 first (the
// BF16 precision: Arm has no bf16 dot product before Armv8.6 BF16, which is not used yet).
void attn_flash_neon(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool);
// The generic rows with NEON GELU and softmax.
const RowKernels& row_kernels_neon();
#endif

}  // namespace kern
}  // namespace ffvo
