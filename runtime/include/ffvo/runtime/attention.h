// Multi-head scaled-dot-product attention, flash style: scores are produced one key block at
// a time for a tile of queries and folded into an online softmax (running max and sum, output
// rescaled when the max grows), so the score matrix is never held whole (spec/runtime.md 0.2:
// at 24 frames one global layer's scores would be 70 GB).
//
//   o[b][i][h*d + c] = sum_j softmax_j(scale * q_i . k_j) v[b][j][h*d + c],
//   j over [kv_begin[i], kv_end[i]) if a window is given, else over all n_kv keys.
//
// Layout: every operand is rows of heads*head_dim floats with a row stride (elements), and a
// batch stride between the b independent sequences (frame attention = B*N sequences), so q, k
// and v can be column slices of one fused qkv GEMM output (ld = 3*heads*head_dim).
// Self-attention passes the same rows for q and k/v; cross-attention a separate query set.
//
// Precision:
//   F32   f32 inner products and softmax.
//   BF16  q, k, v and the probabilities are rounded to bf16 for the two inner products
//         (AMX tiles at the Bf16 ISA level where the CPU has AMX-BF16, else vdpbf16ps there,
//         an emulation with the same rounding below it);
//         the online softmax and all accumulation stay f32. Expect ~1e-2 relative error
//         against f32, as the upstream bf16 pipeline (spec/pi3.md 7).
//   INT8  q.k^T in int8, as SageAttention: k is smoothed by its mean over the keys of each
//         (batch, head) (softmax is blind to the per-query constant this subtracts), q and k
//         get one scale per row (max |x| / 127, round to nearest even); the softmax stays
//         f32. vpdpbusd at the Vnni level with p.v in f32; at the Bf16 level p.v runs on
//         vdpbf16ps (p and v rounded to bf16, as BF16). Below Vnni the same integers and
//         scales run as dequantized f32 (an emulation, for tests and A/B runs, slower than F32).
//         Exact rules: runtime/src/attention_int8.h.
//
// Both inner products (q.k^T and p.v) run on a register-blocked microkernel (per ISA level),
// not on scalar dot products. Work is split over (batch x head x query tile), each output row
// written by exactly one task, and every reduction has a fixed order, so the result is bitwise
// the same at any thread count.
//
// A/B switch: FFVO_ATTN=reference runs the unfused reference below instead (for comparisons;
// it materialises one query row's scores at a time, never the whole matrix either).
#pragma once
#include <cstdint>

namespace ffvo {

class ThreadPool;

enum class AttnPrecision : uint8_t { F32 = 0, BF16 = 1, INT8 = 2 };

// "f32", "bf16", "int8".
const char* attention_precision_name(AttnPrecision p);

struct AttentionArgs {
  const float* q = nullptr;  // [batch][n_q][ld_q], head h at columns h*head_dim
  const float* k = nullptr;  // [batch][n_kv][ld_k]
  const float* v = nullptr;  // [batch][n_kv][ld_v]
  float* o = nullptr;        // [batch][n_q][ld_o]; must not overlap q, k or v
  int64_t ld_q = 0, ld_k = 0, ld_v = 0, ld_o = 0;              // row strides
  int64_t batch_q = 0, batch_k = 0, batch_v = 0, batch_o = 0;  // batch strides
  int64_t batch = 1, n_q = 0, n_kv = 0;
  int heads = 1, head_dim = 64;  // head_dim: a multiple of 16, at most 128
  float scale = 0.125f;          // usually 1/sqrt(head_dim)
  // Optional per-query key window (both or neither): query row i attends to key rows
  // [kv_begin[i], kv_end[i]) with 0 <= begin < end <= n_kv (every query needs >= 1 key).
  // The arrays have n_q entries and are shared by all batches and heads.
  const int64_t* kv_begin = nullptr;
  const int64_t* kv_end = nullptr;
  AttnPrecision precision = AttnPrecision::F32;
};

// Checks the arguments (throws ffvo::Error naming the problem) and runs the flash kernel of
// the active ISA level, or the reference when FFVO_ATTN=reference.
void attention(const AttentionArgs& args, ThreadPool* pool = nullptr);

// The unfused reference: per query row, all its scores are materialised, softmaxed in double
// and applied to v in double (bf16 precision rounds q, k, v and p to bf16 first). Slow; for
// tests and the A/B switch. INT8 precision: the reference on the dequantized int8 q and k.
void attention_reference(const AttentionArgs& args, ThreadPool* pool = nullptr);

// Whether BF16 attention is the faster precision here: AMX tiles (TDPBF16PS, the Bf16 level
// with AMX-BF16, FFVO_AMX not 0) or a CPU where vdpbf16ps is fast (bf16_arithmetic_fast()).
// The model's `auto` attention precision follows it for quantized blobs.
bool attention_bf16_fast();

// Whether INT8 attention has its own kernel here (the Vnni level and above): elsewhere it is an
// emulation. (On AMX hosts BF16 on tiles is still the faster precision: INT8 runs on vectors.)
bool attention_int8_fast();

// Whether INT8 attention runs p.v in bf16 here (vdpbf16ps, the Bf16 level), else in f32.
bool attention_int8_pv_bf16();

// Name of the kernel attention() would run now ("flash_f32_avx512", "reference", ...).
const char* attention_kernel_name(AttnPrecision precision);

// FLOPs of one call (2 inner products of 2 flops per multiply-add), for benchmarks.
double attention_flops(const AttentionArgs& args);

}  // namespace ffvo
