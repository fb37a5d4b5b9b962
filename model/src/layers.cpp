// Transformer blocks and the camera head on the runtime kernels.
#include "ffvo/model/layers.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

// The epilogue of rows [r0, ...) of a chunked call.
Epilogue offset_epilogue(const Epilogue& ep, int64_t r0) {
  Epilogue e = ep;
  if (e.residual) e.residual += r0 * e.ld_residual;
  if (e.bf16_out) e.bf16_out += r0 * e.ld_bf16;
  return e;
}

}  // namespace

void linear_rows(ExecContext& ctx, const float* x, int64_t ldx, int64_t rows, const Linear& w,
                 float* y, int64_t ldy, const Epilogue& ep) {
  if (rows == 0) return;
  if (ctx.observer) (*ctx.observer)(w, x, ldx, rows, y, ldy);
  linear(x, ldx, rows, w.w, y, ldy, ep, ctx.pool);
}

void norm_linear_rows(ExecContext& ctx, const float* x, int64_t ldx, int64_t rows,
                      const Norm& norm, float eps, const Linear& w, float* y, int64_t ldy,
                      const Epilogue& ep) {
  const int64_t k = w.k();
  // The fused LN -> u8 path needs no f32 copy of the normalised rows; the observer does.
  const bool fused = w.w.type() == WeightType::S8 && !ctx.observer;
  for (int64_t r0 = 0; r0 < rows; r0 += ctx.row_chunk) {
    const int64_t rc = std::min(ctx.row_chunk, rows - r0);
    Arena::Mark mark = ctx.arena->mark();
    Epilogue e = offset_epilogue(ep, r0);
    if (fused) {
      QuantizedRows qr;
      qr.m = rc;
      qr.k = k;
      qr.k_padded = quant_k_padded(k);
      qr.ld = qr.k_padded;
      qr.q = ctx.arena->alloc_n<uint8_t>(size_t(rc * qr.ld));
      qr.scale = ctx.arena->alloc_n<float>(size_t(rc));
      qr.zero = ctx.arena->alloc_n<int32_t>(size_t(rc));
      layer_norm_quantize_rows(x + r0 * ldx, ldx, rc, k, norm.w, norm.b, eps, &qr, ctx.pool);
      linear_q(qr, w.w, y + r0 * ldy, ldy, e, ctx.pool);
    } else {
      float* xn = ctx.arena->alloc_n<float>(size_t(rc * k));
      layer_norm_rows(x + r0 * ldx, ldx, xn, k, rc, k, norm.w, norm.b, eps, ctx.pool);
      linear_rows(ctx, xn, k, rc, w, y + r0 * ldy, ldy, e);
    }
    ctx.arena->reset(mark);
  }
}

void transformer_block(ExecContext& ctx, const BlockWeights& w, const BlockShape& shape,
                       float* x, int64_t ldx, int64_t n_seq, int64_t seq_len, bool global) {
  const int64_t d = w.qkv.k(), d3 = w.qkv.n(), mlp = w.fc1.n();
  const int heads = shape.heads;
  const int hd = int(d / heads);
  if (d3 != 3 * d || w.proj.n() != d || w.fc2.n() != d || w.fc2.k() != mlp)
    throw Error("transformer_block " + w.name + ": inconsistent layer shapes");
  // Frame attention: groups of whole sequences, about 2 row chunks of tokens at a time.
  const int64_t group =
      global ? n_seq : std::max<int64_t>(1, std::min(n_seq, 2 * ctx.row_chunk / seq_len));
  for (int64_t s0 = 0; s0 < n_seq; s0 += group) {
    const int64_t ns = std::min(group, n_seq - s0), rows = ns * seq_len;
    float* xg = x + s0 * seq_len * ldx;
    Arena::Mark mark = ctx.arena->mark();
    float* qkv = ctx.arena->alloc_n<float>(size_t(rows * d3));
    norm_linear_rows(ctx, xg, ldx, rows, w.norm1, shape.ln_eps, w.qkv, qkv, d3);
    if (w.q_norm.present()) {
      head_layer_norm_inplace(qkv, d3, rows, heads, hd, w.q_norm.w, w.q_norm.b, shape.qk_eps,
                              ctx.pool);
      head_layer_norm_inplace(qkv + d, d3, rows, heads, hd, w.k_norm.w, w.k_norm.b, shape.qk_eps,
                              ctx.pool);
    }
    if (shape.rope) {
      for (int64_t s = 0; s < ns; ++s) {
        float* base = qkv + s * seq_len * d3;
        rope_apply_inplace(*shape.rope, base, d3, seq_len, heads, 0, ctx.pool);
        rope_apply_inplace(*shape.rope, base + d, d3, seq_len, heads, 0, ctx.pool);
      }
    }
    float* o = ctx.arena->alloc_n<float>(size_t(rows * d));
    AttentionArgs a;
    a.q = qkv;
    a.k = qkv + d;
    a.v = qkv + 2 * d;
    a.o = o;
    a.ld_q = a.ld_k = a.ld_v = d3;
    a.ld_o = d;
    if (global) {
      a.batch = 1;
      a.n_q = a.n_kv = rows;
      a.batch_q = a.batch_k = a.batch_v = rows * d3;
      a.batch_o = rows * d;
    } else {
      a.batch = ns;
      a.n_q = a.n_kv = seq_len;
      a.batch_q = a.batch_k = a.batch_v = seq_len * d3;
      a.batch_o = seq_len * d;
    }
    a.heads = heads;
    a.head_dim = hd;
    a.scale = float(1.0 / std::sqrt(double(hd)));
    a.precision = ctx.attn;
    attention(a, ctx.pool);
    Epilogue ep1;
    ep1.gamma = w.ls1;
    ep1.residual = xg;
    ep1.ld_residual = ldx;
    linear_rows(ctx, o, d, rows, w.proj, xg, ldx, ep1);
    ctx.arena->reset(mark);

    for (int64_t r0 = 0; r0 < rows; r0 += ctx.row_chunk) {
      const int64_t rc = std::min(ctx.row_chunk, rows - r0);
      Arena::Mark m2 = ctx.arena->mark();
      float* h = ctx.arena->alloc_n<float>(size_t(rc * mlp));
      Epilogue gelu;
      gelu.act = Activation::Gelu;
      norm_linear_rows(ctx, xg + r0 * ldx, ldx, rc, w.norm2, shape.ln_eps, w.fc1, h, mlp, gelu);
      Epilogue ep2;
      ep2.gamma = w.ls2;
      ep2.residual = xg + r0 * ldx;
      ep2.ld_residual = ldx;
      linear_rows(ctx, h, mlp, rc, w.fc2, xg + r0 * ldx, ldx, ep2);
      ctx.arena->reset(m2);
    }
  }
}

void camera_head_forward(ExecContext& ctx, const CameraHeadWeights& w, float* g, int64_t rows,
                         float* t_out, float* rot_out) {
  const int64_t width = w.more0.n();
  Arena::Mark mark = ctx.arena->mark();
  float* a = ctx.arena->alloc_n<float>(size_t(rows * width));
  float* b = ctx.arena->alloc_n<float>(size_t(rows * width));
  Epilogue relu;
  relu.act = Activation::Relu;
  for (int blk = 0; blk < 2; ++blk) {
    linear_rows(ctx, g, width, rows, w.res[blk][0], a, width, relu);
    linear_rows(ctx, a, width, rows, w.res[blk][1], b, width, relu);
    Epilogue skip = relu;  // g + ReLU(L3(.)): the activation comes before the residual add
    skip.residual = g;
    skip.ld_residual = width;
    linear_rows(ctx, b, width, rows, w.res[blk][2], g, width, skip);
  }
  // Mean over the tokens, accumulated in double.
  std::vector<double> acc(size_t(width), 0.0);
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < width; ++c) acc[size_t(c)] += g[r * width + c];
  for (int64_t c = 0; c < width; ++c) a[c] = float(acc[size_t(c)] / double(rows));
  linear_rows(ctx, a, width, 1, w.more0, b, width, relu);
  linear_rows(ctx, b, width, 1, w.more2, a, width, relu);
  linear_rows(ctx, a, width, 1, w.fc_t, t_out, w.fc_t.n());
  linear_rows(ctx, a, width, 1, w.fc_rot, rot_out, w.fc_rot.n());
  ctx.arena->reset(mark);
}

}  // namespace ffvo::model
