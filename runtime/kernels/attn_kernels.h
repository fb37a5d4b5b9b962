// Internal: the flash-attention kernels behind attention.h, one per ISA level. Arguments are
// already checked by runtime/src/attention.cpp. Tests call them directly to compare levels.
#pragma once
#include "ffvo/runtime/attention.h"

namespace ffvo {
namespace kern {

// f32 flash kernels; emulate_bf16 rounds q, k, v and the probabilities to bf16 first (the BF16
// precision on levels without vdpbf16ps).
void attn_flash_generic(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool);
#if defined(__x86_64__) || defined(_M_X64)
void attn_flash_avx2(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool);
void attn_flash_avx512(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool);
// BF16 precision on vdpbf16ps (Bf16 level).
void attn_flash_bf16(const AttentionArgs& a, ThreadPool* pool);
// BF16 precision on AMX tiles (TDPBF16PS); only where attn_flash_amx_available().
bool attn_flash_amx_available();
void attn_flash_amx_bf16(const AttentionArgs& a, ThreadPool* pool);
#endif

}  // namespace kern
}  // namespace ffvo
