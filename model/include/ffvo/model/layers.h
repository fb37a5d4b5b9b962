// The transformer building blocks of the model, on the runtime's kernels (gemm.h, ops.h,
// attention.h). Internal to ffvo_model (the public API is model.h); exposed as a header so the
// quantization tool and the tests can drive single blocks.
//
// Memory: every temporary comes from the context's Arena and is released when the call
// returns, so after a warm-up pass nothing is heap-allocated per block. Token rows are
// processed in chunks (LayerNorm scratch, MLP hidden) so the scratch does not grow with the
// frame count, except the q/k/v and attention output of a global layer, which need all rows.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "ffvo/model/weights.h"
#include "ffvo/runtime/arena.h"
#include "ffvo/runtime/attention.h"
#include "ffvo/runtime/ops.h"
#include "ffvo/runtime/thread_pool.h"

namespace ffvo::model {

// Observes every GEMM: its name, input rows (f32, before quantization) and output rows.
// Used by the sensitivity report; null in normal runs.
using LinearObserver = std::function<void(const Linear& layer, const float* x, int64_t ldx,
                                          int64_t rows, const float* y, int64_t ldy)>;

struct ExecContext {
  ThreadPool* pool = nullptr;
  Arena* arena = nullptr;
  AttnPrecision attn = AttnPrecision::F32;
  int64_t row_chunk = 2048;  // rows per LayerNorm / MLP chunk
  const LinearObserver* observer = nullptr;
};

// y = x·Wᵀ + b through the epilogue.
void linear_rows(ExecContext& ctx, const float* x, int64_t ldx, int64_t rows, const Linear& w,
                 float* y, int64_t ldy, const Epilogue& ep = {});
// y = LayerNorm(x)·Wᵀ + b; int8 layers take the fused LayerNorm -> per-token quantize path.
void norm_linear_rows(ExecContext& ctx, const float* x, int64_t ldx, int64_t rows,
                      const Norm& norm, float eps, const Linear& w, float* y, int64_t ldy,
                      const Epilogue& ep = {});

struct BlockShape {
  int heads = 1;
  float ln_eps = 1e-6f, qk_eps = 1e-5f;
  const RopeTable* rope = nullptr;  // rows = seq_len, applied to every sequence; null = no RoPE
};

// One pre-norm block in place on x (n_seq sequences of seq_len rows, row stride ldx):
//   x += ls1 ⊙ proj(attn(LN1 x));  x += ls2 ⊙ fc2(GELU(fc1(LN2 x)))
// global = false: each sequence attends to itself (frame attention; sequences are processed
// in groups to bound the scratch); global = true: all n_seq·seq_len rows form one sequence.
void transformer_block(ExecContext& ctx, const BlockWeights& w, const BlockShape& shape,
                       float* x, int64_t ldx, int64_t n_seq, int64_t seq_len, bool global);

// pi3 camera_head / FFVO pose head on g (rows x width), g overwritten by the residual blocks.
// pool_rows: mean over the rows after the residual blocks (pi3: patch tokens) when > 1.
// Writes t[3] and rot_raw[rot_out] for one pose.
void camera_head_forward(ExecContext& ctx, const CameraHeadWeights& w, float* g, int64_t rows,
                         float* t_out, float* rot_out);

}  // namespace ffvo::model
