// The FFVO pose decoder (spec/ffvo.md 2, docs/reference.md 2): camera tokens from region means,
// local / global temporal cross-attention stages, frame blocks, mean-token readout, 6-D head.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "ffvo/model/model.h"
#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

void emit(const RunOptions& ro, const std::string& name, int frame, const float* data,
          int64_t rows, int64_t cols, int64_t ld) {
  if (ro.hook) (*ro.hook)(name, frame, data, rows, cols, ld);
}

// Per-frame rows [first, first + n) of the token buffer z (frames of `per_frame` rows).
void emit_frames(const RunOptions& ro, const std::string& name, const float* z, int t,
                 int64_t per_frame, int64_t first, int64_t n, int64_t d) {
  if (!ro.hook) return;
  for (int f = 0; f < t; ++f) emit(ro, name, f, z + (f * per_frame + first) * d, n, d, d);
}

}  // namespace

const RopeTable& Model::rope1d_for(int t, int per_frame, int head_dim) {
  std::array<int, 5> key{-1, t, per_frame, 0, head_dim};
  auto it = rope_cache_.find(key);
  if (it != rope_cache_.end()) return it->second;
  const int64_t rows = int64_t(t) * per_frame;
  std::vector<int32_t> pos(static_cast<size_t>(rows));
  for (int64_t r = 0; r < rows; ++r) pos[size_t(r)] = int32_t(r / per_frame);
  RopeTable tab = make_rope1d_table(pos.data(), rows, head_dim, config().pd.rope_base);
  return rope_cache_.emplace(key, std::move(tab)).first->second;
}

// Camera tokens of frame t query [X~; C~] of the frames in the window (window < 0: all).
void Model::temporal_block(const TemporalWeights& w, float* z, const Geometry& g, int window) {
  const PoseDecoderConfig& pd = config().pd;
  const int64_t d = pd.dim, m = pd.cam_tokens(), l = g.s + m, t = g.t;
  const int heads = pd.heads, hd = int(d / heads);
  Arena::Mark mark = arena_->mark();
  float* cam = arena_->alloc_n<float>(size_t(t * m * d));
  for (int64_t f = 0; f < t; ++f)
    std::memcpy(cam + f * m * d, z + (f * l + g.s) * d, sizeof(float) * size_t(m * d));

  float* q = arena_->alloc_n<float>(size_t(t * m * d));
  norm_linear_rows(ctx_, cam, d, t * m, w.norm_q, pd.ln_eps, w.q, q, d);
  head_layer_norm_inplace(q, d, t * m, heads, hd, w.q_norm.w, w.q_norm.b, pd.qk_norm_eps,
                          ctx_.pool);
  rope_apply_inplace(rope1d_for(int(t), int(m), hd), q, d, t * m, heads, 0, ctx_.pool);

  float* kv = arena_->alloc_n<float>(size_t(t * l * 2 * d));
  norm_linear_rows(ctx_, z, d, t * l, w.norm_kv, pd.ln_eps, w.kv, kv, 2 * d);
  head_layer_norm_inplace(kv, 2 * d, t * l, heads, hd, w.k_norm.w, w.k_norm.b, pd.qk_norm_eps,
                          ctx_.pool);
  rope_apply_inplace(rope1d_for(int(t), int(l), hd), kv, 2 * d, t * l, heads, 0, ctx_.pool);

  int64_t* begin = arena_->alloc_n<int64_t>(size_t(t * m));
  int64_t* end = arena_->alloc_n<int64_t>(size_t(t * m));
  for (int64_t f = 0; f < t; ++f) {
    int64_t lo = window < 0 ? 0 : std::max<int64_t>(0, f - window);
    int64_t hi = window < 0 ? t : std::min<int64_t>(t, f + window + 1);
    for (int64_t i = 0; i < m; ++i) {
      begin[f * m + i] = lo * l;
      end[f * m + i] = hi * l;
    }
  }
  float* o = arena_->alloc_n<float>(size_t(t * m * d));
  AttentionArgs a;
  a.q = q;
  a.k = kv;
  a.v = kv + d;
  a.o = o;
  a.ld_q = d;
  a.ld_k = a.ld_v = 2 * d;
  a.ld_o = d;
  a.batch = 1;
  a.n_q = t * m;
  a.n_kv = t * l;
  a.batch_q = a.n_q * d;
  a.batch_k = a.batch_v = a.n_kv * 2 * d;
  a.batch_o = a.n_q * d;
  a.heads = heads;
  a.head_dim = hd;
  a.scale = float(1.0 / std::sqrt(double(hd)));
  a.precision = ctx_.attn;
  if (window >= 0) {
    a.kv_begin = begin;
    a.kv_end = end;
  }
  attention(a, ctx_.pool);
  Epilogue ep1;
  ep1.gamma = w.ls1;
  ep1.residual = cam;
  ep1.ld_residual = d;
  linear_rows(ctx_, o, d, t * m, w.proj, cam, d, ep1);

  const int64_t mlp = w.fc1.n();
  float* h = arena_->alloc_n<float>(size_t(t * m * mlp));
  Epilogue gelu;
  gelu.act = Activation::Gelu;
  norm_linear_rows(ctx_, cam, d, t * m, w.norm2, pd.ln_eps, w.fc1, h, mlp, gelu);
  Epilogue ep2;
  ep2.gamma = w.ls2;
  ep2.residual = cam;
  ep2.ld_residual = d;
  linear_rows(ctx_, h, mlp, t * m, w.fc2, cam, d, ep2);

  for (int64_t f = 0; f < t; ++f)
    std::memcpy(z + (f * l + g.s) * d, cam + f * m * d, sizeof(float) * size_t(m * d));
  arena_->reset(mark);
}

std::vector<Pose> Model::pose_decoder(const float* feat, int64_t ld_feat, const Geometry& g,
                                      ChunkOutput* out, const RunOptions& ro) {
  const Pi3Config& c = config().pi3;
  const PoseDecoderConfig& pd = config().pd;
  const PoseDecoderWeights& pw = weights_->pose();
  const int mh = pd.cam_grid_h, mw = pd.cam_grid_w;
  if (g.h < mh || g.w < mw)
    throw Error("pose decoder: frame size " + std::to_string(g.width) + "x" +
                std::to_string(g.height) + " gives a " + std::to_string(g.h) + "x" +
                std::to_string(g.w) + " patch grid, smaller than the " + std::to_string(mh) +
                "x" + std::to_string(mw) + " camera-token grid");
  const int64_t d = pd.dim, m = pd.cam_tokens(), l = g.s + m, t = g.t;
  const int nreg = c.dec_registers;
  Arena::Mark mark = arena_->mark();
  float* z = arena_->alloc_n<float>(size_t(t * l * d));  // per frame [X_t (S rows); C_t (M rows)]
  for_each_frame(int(t), ro, [&](ExecContext& ctx, int f) {
    linear_rows(ctx, feat + f * g.s * ld_feat, ld_feat, g.s, pw.projects, z + f * l * d, d);
  });
  emit_frames(ro, "pd.projects", z, int(t), l, 0, g.s, d);

  // Camera tokens: region means of the patch tokens (registers excluded) + slot embedding.
  for (int64_t f = 0; f < t; ++f) {
    const float* patches = z + (f * l + nreg) * d;
    for (int a = 0; a < mh; ++a)
      for (int b = 0; b < mw; ++b) {
        const int r0 = a * g.h / mh, r1 = (a + 1) * g.h / mh;
        const int c0 = b * g.w / mw, c1 = (b + 1) * g.w / mw;
        const int i = a * mw + b;
        float* dst = z + (f * l + g.s + i) * d;
        const double inv = 1.0 / double((r1 - r0) * (c1 - c0));
        for (int64_t j = 0; j < d; ++j) {
          double acc = 0;
          for (int r = r0; r < r1; ++r)
            for (int cc = c0; cc < c1; ++cc) acc += patches[(int64_t(r) * g.w + cc) * d + j];
          dst[j] = float(acc * inv) + pw.cam_embed[i * d + j];
        }
      }
  }
  emit_frames(ro, "pd.cam_init", z, int(t), l, g.s, m, d);

  BlockShape shape;
  shape.heads = pd.heads;
  shape.ln_eps = pd.ln_eps;
  shape.qk_eps = pd.qk_norm_eps;
  shape.rope = &rope2d_for(g.h, g.w, nreg, int(m), int(d / pd.heads));
  for (int s = 0; s < pd.stages(); ++s) {
    frame_block(pw.stage_frame[size_t(s)], shape, z, d, int(t), l, ro);
    std::string sp = "pd.stages." + std::to_string(s) + ".";
    emit_frames(ro, sp + "frame_x", z, int(t), l, 0, g.s, d);
    emit_frames(ro, sp + "frame_c", z, int(t), l, g.s, m, d);
    temporal_block(pw.stage_temporal[size_t(s)], z, g, s < pd.local_stages ? pd.window : -1);
    emit_frames(ro, sp + "temporal_c", z, int(t), l, g.s, m, d);
  }
  for (int j = 0; j < pd.frame_blocks; ++j) {
    frame_block(pw.frame_blocks[size_t(j)], shape, z, d, int(t), l, ro);
    std::string bp = "pd.frame_blocks." + std::to_string(j) + ".";
    emit_frames(ro, bp + "x", z, int(t), l, 0, g.s, d);
    emit_frames(ro, bp + "c", z, int(t), l, g.s, m, d);
  }

  // Readout: mean camera token -> linear_out -> head (6-D rotation, Gram-Schmidt).
  float* cbar = arena_->alloc_n<float>(size_t(t * d));
  for (int64_t f = 0; f < t; ++f)
    for (int64_t j = 0; j < d; ++j) {
      double acc = 0;
      for (int64_t i = 0; i < m; ++i) acc += z[(f * l + g.s + i) * d + j];
      cbar[f * d + j] = float(acc / double(m));
    }
  emit(ro, "pd.cbar", -1, cbar, t, d, d);
  if (out) {
    out->camera_token_dim = int(d);
    out->camera_tokens.assign(cbar, cbar + t * d);
  }
  const int64_t wh = pw.linear_out.n();
  float* gout = arena_->alloc_n<float>(size_t(t * wh));
  linear_rows(ctx_, cbar, d, t, pw.linear_out, gout, wh);
  emit(ro, "pd.linear_out", -1, gout, t, wh, wh);
  std::vector<Pose> poses(static_cast<size_t>(t));
  std::vector<float> trans(size_t(t * 3)), rot6(size_t(t * 6));
  for (int64_t f = 0; f < t; ++f) {
    camera_head_forward(ctx_, pw.head, gout + f * wh, 1, &trans[size_t(f * 3)],
                        &rot6[size_t(f * 6)]);
    poses[size_t(f)] = make_pose(rot6_to_so3(&rot6[size_t(f * 6)]), &trans[size_t(f * 3)]);
  }
  emit(ro, "pd.trans", -1, trans.data(), t, 3, 3);
  emit(ro, "pd.rot6", -1, rot6.data(), t, 6, 6);
  if (ro.hook)
    for (int64_t f = 0; f < t; ++f) emit(ro, "pd.poses", int(f), poses[size_t(f)].data(), 4, 4, 4);
  arena_->reset(mark);
  return poses;
}

}  // namespace ffvo::model
