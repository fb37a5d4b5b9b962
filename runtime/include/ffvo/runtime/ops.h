// Element-wise and row-wise float kernels of the runtime: LayerNorm (plain, fused with the
// per-token u8 quantization that feeds the int8 GEMM, and per-head for QK-norm), GELU, ReLU,
// softmax, residual/LayerScale helpers and RoPE (2-D as in pi3, 1-D temporal as in FFVO).
//
// All of them are memory-bound (spec/runtime.md 2.4), so each is one pass over its rows.
// Every function dispatches once per call on active_isa() (generic, avx2, avx512 row tables;
// quantization is bit-identical at every level), and gives results that do not
// depend on the thread count: rows are split into fixed chunks and each row is computed the
// same way whichever thread runs it. Matrices are rows with a row stride `ld` (in elements), so
// a kernel can work on a column slice of a wider buffer (q, k or v inside one qkv output).
// Bad shapes (negative sizes, ld < row length, null buffers for non-empty work) throw
// ffvo::Error naming the function.
#pragma once
#include <cstdint>
#include <vector>

#include "ffvo/runtime/quant_rows.h"

namespace ffvo {

class ThreadPool;

// ---- LayerNorm --------------------------------------------------------------------------
// y[i][:] = (x[i][:] - mean_i) / sqrt(var_i + eps) * gamma + beta over rows of n values.
// Biased variance, as torch.nn.LayerNorm. Mean and variance are accumulated in f32 with a
// two-pass (mean first, then squared deviations), so large offsets do not cancel.
// gamma / beta may be null (then 1 / 0). y may equal x (in place) when ldy == ldx.
void layer_norm_rows(const float* x, int64_t ldx, float* y, int64_t ldy, int64_t m, int64_t n,
                     const float* gamma, const float* beta, float eps,
                     ThreadPool* pool = nullptr);

// Per-head LayerNorm (QK-norm of pi3 / FFVO): each row of x holds `heads` vectors of head_dim
// at columns h*head_dim..; LayerNorm(head_dim) with the shared gamma/beta (head_dim each) is
// applied to every head of every row, in place. eps is 1e-5 in pi3 (torch's default).
void head_layer_norm_inplace(float* x, int64_t ldx, int64_t m, int heads, int head_dim,
                             const float* gamma, const float* beta, float eps,
                             ThreadPool* pool = nullptr);

// ---- per-token quantization --------------------------------------------------------------
// THE quantization rule, identical to ffvo::quantize_rows of the int8 GEMM (gemm.h), bit for
// bit (tests/runtime/test_ops.cpp checks it against quantize_rows):
//   per row:  lo = min(min_j x_j, 0), hi = max(max_j x_j, 0)
//             scale = (hi - lo) / 255, or 1 when hi == lo (an all-zero row)
//             inv = 1 / scale;  zero = clamp(nearbyint(-lo * inv), 0, 255)
//             q_j = clamp(nearbyint(x_j * inv) + zero, 0, 255)
//   all in f32; nearbyint rounds half to even (default FP environment). Columns k..k_padded-1
//   get q = zero so the padding contributes nothing after the zero-point correction.
//
// Fused LayerNorm -> quantize: out->q / scale / zero must hold m rows with
// out->ld >= quant_k_padded(n); out->m, k and k_padded are set here (as quantize_rows does).
// The normalised row is quantized from the same f32 values layer_norm_rows writes, so
// layer_norm_quantize_rows == quantize_rows(layer_norm_rows(x)) exactly.
void layer_norm_quantize_rows(const float* x, int64_t ldx, int64_t m, int64_t n,
                              const float* gamma, const float* beta, float eps,
                              QuantizedRows* out, ThreadPool* pool = nullptr);

// The same quantization without the LayerNorm, on this file's row kernels (the GEMM's
// quantize_rows gives the same bytes; either may be used).
void quantize_rows_ops(const float* x, int64_t ldx, int64_t m, int64_t n, QuantizedRows* out,
                       ThreadPool* pool = nullptr);

// ---- activations ---------------------------------------------------------------------------
// GELU, exact erf form: 0.5 x (1 + erf(x / sqrt 2)), in place over rows of n values. AVX2 and
// AVX-512: error <= 1.1e-7 |x|, and <= 4e-7 relative in the negative tail where GELU is tiny (measured in
// tests/runtime/test_ops.cpp); the generic level evaluates erfc in double.
void gelu_rows(float* x, int64_t ldx, int64_t m, int64_t n, ThreadPool* pool = nullptr);
void relu_rows(float* x, int64_t ldx, int64_t m, int64_t n, ThreadPool* pool = nullptr);
// Contiguous conveniences.
inline void gelu(float* x, int64_t n, ThreadPool* pool = nullptr) { gelu_rows(x, n, 1, n, pool); }
inline void relu(float* x, int64_t n, ThreadPool* pool = nullptr) { relu_rows(x, n, 1, n, pool); }

// Numerically safe softmax over each row (max subtracted first), in place.
void softmax_rows(float* x, int64_t ldx, int64_t m, int64_t n, ThreadPool* pool = nullptr);

// ---- residual / LayerScale helpers ---------------------------------------------------------
// y[i][j] += x[i][j] * (gamma ? gamma[j] : 1): the LayerScale + residual add of every block.
void add_scaled_rows(float* y, int64_t ldy, const float* x, int64_t ldx, int64_t m, int64_t n,
                     const float* gamma, ThreadPool* pool = nullptr);
// y[i][j] += b[j] (a bias row broadcast over rows).
void add_row_bias(float* y, int64_t ldy, int64_t m, int64_t n, const float* b,
                  ThreadPool* pool = nullptr);
// y[j] = a[j] + b[j]; y may alias a or b.
void add(const float* a, const float* b, float* y, int64_t n);
// x[j] *= s.
void scale(float* x, int64_t n, float s);

// ---- RoPE ----------------------------------------------------------------------------------
// Rotate-half layout: a pair (a, b) = (v[k], v[k + half]) becomes
//   (a cos t - b sin t, b cos t + a sin t),  t = pos * omega_k.
// The cos/sin tables depend only on the positions and head_dim, so they are built once per
// shape (RopeTable) and applied to every layer's q and k.
struct RopeTable {
  int head_dim = 0;          // the head vector the table applies to
  int64_t rows = 0;          // one entry per token row
  int n_freq = 0;            // pairs per row: head_dim/2 (both halves' pairs, see below)
  std::vector<float> cos_t;  // [rows][n_freq]
  std::vector<float> sin_t;  // [rows][n_freq]
  // For 2-D tables the first head_dim/4 pairs rotate dims [0, hd/2) by y, the next hd/4 pairs
  // dims [hd/2, hd) by x; for 1-D tables the hd/2 pairs rotate (k, k + hd/2) by the position.
  bool two_d = false;
};

// pi3 RoPE2D: head_dim divisible by 4; dims [0, hd/2) rotated by y, [hd/2, hd) by x; within a
// half of h2 = hd/2 dims, pair (k, k + h2/2) uses omega_k = base^(-2k/h2) (base 100 in pi3).
// pos_yx holds rows pairs (y, x). round_angle_bf16 rounds the f32 angle to bf16 before cos/sin,
// as the upstream bf16 autocast pipeline does (spec/pi3.md 7); false for the fp32 reference.
RopeTable make_rope2d_table(const int32_t* pos_yx, int64_t rows, int head_dim, float base,
                            bool round_angle_bf16 = false);
// 1-D RoPE (FFVO temporal): pair (k, k + hd/2), omega_k = base^(-2k/hd) (base 1000).
RopeTable make_rope1d_table(const int32_t* pos, int64_t rows, int head_dim, float base,
                            bool round_angle_bf16 = false);

// Applies the table in place to x: rows x heads head vectors, row r of x uses table row
// table_row0 + r, head h at columns h*head_dim. Angles follow torch: omega_k = 1 / base^(e_k)
// in f32, theta = f32(pos) * omega_k in f32, cos/sin of that f32 angle (computed in double,
// rounded to f32).
void rope_apply_inplace(const RopeTable& table, float* x, int64_t ldx, int64_t rows, int heads,
                        int64_t table_row0 = 0, ThreadPool* pool = nullptr);

}  // namespace ffvo
