// Internal: the flash-attention kernels behind attention.h, one per ISA level. Arguments are
// already checked by runtime/src/attention.cpp. Tests call them directly to compare levels.
#pragma once
#include <stdint.h>

#include "ffvo/runtime/attention.h"

namespace ffvo {
namespace kern {

// The INT8 precision's quantized q and smoothed k of one call (runtime/src/attention_int8.h):
// rows of head_dim int8 values, [batch][heads][rows][head_dim], and one scale per row,
// [batch][heads][rows]. Plain pointers: the per-ISA kernel instantiates no std:: code.
struct Int8QkView {
  const int8_t* q = nullptr;
  const int8_t* k = nullptr;
  const float* q_scale = nullptr;
  const float* k_scale = nullptr;
  int64_t n_q = 0, n_kv = 0;
  int heads = 1, head_dim = 64;
};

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
// INT8 precision on vpdpbusd (Vnni level): q.k^T from qk's integers and scales, the softmax
// and p.v in f32 as flash_f32_avx512.
void attn_flash_int8_vnni(const AttentionArgs& a, const Int8QkView& qk, ThreadPool* pool);
// INT8 precision at the Bf16 level: q.k^T on vpdpbusd, p.v on vdpbf16ps (P and V in bf16).
void attn_flash_int8_bf16(const AttentionArgs& a, const Int8QkView& qk, ThreadPool* pool);
#endif

}  // namespace kern
}  // namespace ffvo
