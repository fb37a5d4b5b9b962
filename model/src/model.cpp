// The FFVO forward pass: pi3 encoder (per frame), decoder (all frames), heads (per frame) and
// the pose decoder (spec/pi3.md 3-5, spec/ffvo.md 2).
#include "ffvo/model/model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/op_counters.h"
#include "ffvo/runtime/resize.h"

namespace ffvo::model {

namespace {

void emit(const RunOptions& ro, const std::string& name, int frame, const float* data,
          int64_t rows, int64_t cols, int64_t ld) {
  if (ro.hook) (*ro.hook)(name, frame, data, rows, cols, ld);
}

// Linear head output [P][ch*p*p] -> pixels [H][W][ch]: element ch*p*p + i*p + j of patch (r, c)
// is channel ch at pixel (p*r + i, p*c + j) (spec/pi3.md 5.2).
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void pixel_shuffle(const float* raw, int h, int w, int p, int ch, float* out) {
  const int W = w * p;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const float* src = raw + (int64_t(r) * w + c) * ch * p * p;
      for (int k = 0; k < ch; ++k)
        for (int i = 0; i < p; ++i)
          for (int j = 0; j < p; ++j)
            out[((int64_t(r) * p + i) * W + int64_t(c) * p + j) * ch + k] =
                src[k * p * p + i * p + j];
    }
}

}  // namespace

namespace {
const char* const kAttentionOptions[] = {"auto", "f32", "bf16", "int8"};
}  // namespace

bool is_attention_option(const std::string& s) {
  for (const char* o : kAttentionOptions) {
    if (s == o) return true;
  }
  return false;
}

std::string attention_options(const char* sep) {
  std::string r;
  for (const char* o : kAttentionOptions) r += (r.empty() ? "" : sep) + std::string(o);
  return r;
}

Model::Model(const std::string& blob_path, const ModelOptions& opts) {
  if (opts.threads > 0) own_pool_ = std::make_unique<ThreadPool>(opts.threads);
  ctx_.pool = own_pool_ ? own_pool_.get() : &ThreadPool::global();
  arena_ = std::make_unique<Arena>();
  ctx_.arena = arena_.get();
  weights_ = std::make_unique<ModelWeights>(blob_path, ctx_.pool);
  const char* fp = std::getenv("FFVO_FRAME_PARALLEL");
  frame_parallel_ = opts.frame_parallel && !(fp && *fp == '0');
  if (opts.attention == "f32") {
    ctx_.attn = AttnPrecision::F32;
  } else if (opts.attention == "bf16") {
    ctx_.attn = AttnPrecision::BF16;
  } else if (opts.attention == "int8") {
    ctx_.attn = AttnPrecision::INT8;
  } else if (opts.attention == "auto") {
    // bf16 attention only where it is the fast kernel (AMX tiles, or vdpbf16ps on CPUs where it
    // is fast): on Intel cores without AMX vdpbf16ps makes the flash kernel 0.7x the f32 one
    // (docs/perf_attention.md), and below the Bf16 level "bf16" means f32 with extra rounding.
    ctx_.attn = weights_->precision() != "f32" && attention_bf16_fast() ? AttnPrecision::BF16
                                                                        : AttnPrecision::F32;
  } else {
    throw Error("model: unknown attention precision '" + opts.attention + "' (" +
                attention_options("|") + ")");
  }
}

Model::~Model() = default;

FrameRequirements Model::requirements() const {
  FrameRequirements r;
  r.patch = config().pi3.patch_size;
  if (config().has_pose_decoder) {
    r.min_patch_rows = config().pd.cam_grid_h;
    r.min_patch_cols = config().pd.cam_grid_w;
  }
  return r;
}

const std::vector<float>& Model::pos_embed_for(int h, int w) {
  auto key = std::make_pair(h, w);
  auto it = pos_cache_.find(key);
  if (it != pos_cache_.end()) return it->second;
  const Pi3Config& c = config().pi3;
  const int64_t d = c.enc_dim, g = c.pos_grid;
  const float* grid = weights_->pi3().pos_embed + d;  // skip the CLS entry
  std::vector<float> out(size_t(h) * w * d);
  if (h == w && int64_t(h) * w == g * g) {
    std::memcpy(out.data(), grid, out.size() * sizeof(float));
  } else {
    resize_aa_hwc(grid, g, g, d, out.data(), h, w, ResizeFilter::Bicubic, ctx_.pool);
  }
  return pos_cache_.emplace(key, std::move(out)).first->second;
}

const RopeTable& Model::rope2d_for(int h, int w, int n_before, int n_after, int head_dim) {
  std::array<int, 5> key{h, w, n_before, n_after, head_dim};
  auto it = rope_cache_.find(key);
  if (it != rope_cache_.end()) return it->second;
  const int64_t rows = int64_t(n_before) + int64_t(h) * w + n_after;
  std::vector<int32_t> pos(size_t(2 * rows), 0);  // registers / camera tokens: (0, 0)
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      int64_t i = n_before + int64_t(r) * w + c;
      pos[size_t(2 * i)] = r + 1;
      pos[size_t(2 * i + 1)] = c + 1;
    }
  RopeTable t = make_rope2d_table(pos.data(), rows, head_dim, config().pi3.rope_base);
  return rope_cache_.emplace(key, std::move(t)).first->second;
}

int Model::parallel_frames(int t, const RunOptions& ro) const {
  const int nt = ctx_.pool ? ctx_.pool->n_threads() : 1;
  if (!frame_parallel_ || nt < 2 || t < nt || ro.hook || ctx_.observer) return 0;
  return t / nt * nt;  // whole rounds of nt frames
}

void Model::run_parallel_frames(int n, const std::function<void(ExecContext&, int)>& fn) {
  if (n == 0) return;
  const int nt = ctx_.pool->n_threads();
  while (int(frame_arenas_.size()) < nt) frame_arenas_.push_back(std::make_unique<Arena>());
  std::exception_ptr error;
  std::mutex error_mutex;
  parallel_for(ctx_.pool, n, [&](int64_t f, int thread) {
    ExecContext c = ctx_;
    c.pool = nullptr;
    c.arena = frame_arenas_[size_t(thread)].get();
    const Arena::Mark mark = c.arena->mark();
    try {
      fn(c, int(f));
    } catch (...) {  // a pool worker must not throw: the first error is rethrown below
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
    c.arena->reset(mark);
  });
  if (error) std::rethrow_exception(error);
}

void Model::for_each_frame(int t, const RunOptions& ro,
                           const std::function<void(ExecContext&, int)>& fn) {
  const int n = parallel_frames(t, ro);
  run_parallel_frames(n, fn);
  for (int f = n; f < t; ++f) fn(ctx_, f);  // the frames left over, op-parallel
}

void Model::frame_block(const BlockWeights& w, const BlockShape& shape, float* x, int64_t ldx,
                        int t, int64_t rows, const RunOptions& ro) {
  const int n = parallel_frames(t, ro);
  run_parallel_frames(n, [&](ExecContext& ctx, int f) {
    transformer_block(ctx, w, shape, x + int64_t(f) * rows * ldx, ldx, 1, rows, false);
  });
  // The rest in one op-parallel call: transformer_block groups its sequences into long GEMMs.
  if (n < t) transformer_block(ctx_, w, shape, x + int64_t(n) * rows * ldx, ldx, t - n, rows, false);
}

void Model::encode_frame(ExecContext& ctx, const float* img, const Geometry& g,
                         const std::vector<float>& pos, float* dec_row, const RunOptions& ro) {
  const Pi3Config& c = config().pi3;
  const Pi3Weights& pw = weights_->pi3();
  const int64_t d = c.enc_dim, ld_dec = 2 * c.dec_dim, kdim = c.patch_dim();
  const int p = c.patch_size, nreg = c.enc_registers;
  const int64_t plane = int64_t(g.height) * g.width;
  Arena::Mark mark = ctx.arena->mark();

  // Patch vectors ordered (channel, ky, kx), ImageNet-normalised with a true division.
  float* patches = ctx.arena->alloc_n<float>(size_t(g.p * kdim));
  for (int r = 0; r < g.h; ++r)
    for (int col = 0; col < g.w; ++col) {
      float* dst = patches + (int64_t(r) * g.w + col) * kdim;
      for (int ch = 0; ch < 3; ++ch)
        for (int ky = 0; ky < p; ++ky) {
          const float* src = img + ch * plane + int64_t(r * p + ky) * g.width + col * p;
          for (int kx = 0; kx < p; ++kx)
            *dst++ = (src[kx] - pw.image_mean[ch]) / pw.image_std[ch];
        }
    }
  float* tok = ctx.arena->alloc_n<float>(size_t(g.s_enc * d));
  float* ptok = tok + (1 + nreg) * d;
  linear_rows(ctx, patches, kdim, g.p, pw.patch_embed, ptok, d);
  emit(ro, "enc.patch_embed", -2, ptok, g.p, d, d);
  add_scaled_rows(ptok, d, pos.data(), d, g.p, d, nullptr, ctx.pool);
  add(pw.cls_token, pw.pos_embed, tok, d);  // CLS + pos_embed[0]
  if (nreg > 0) std::memcpy(tok + d, pw.enc_registers, sizeof(float) * size_t(nreg * d));
  emit(ro, "enc.tokens", -2, tok, g.s_enc, d, d);

  BlockShape shape;
  shape.heads = c.enc_heads;
  shape.ln_eps = c.ln_eps;
  for (int i = 0; i < c.enc_depth; ++i) {
    transformer_block(ctx, pw.encoder[size_t(i)], shape, tok, d, 1, g.s_enc, false);
    emit(ro, "enc.block." + std::to_string(i), -2, tok, g.s_enc, d, d);
  }
  if (ro.hook) {
    float* normed = ctx.arena->alloc_n<float>(size_t(g.s_enc * d));
    layer_norm_rows(tok, d, normed, d, g.s_enc, d, pw.encoder_norm.w, pw.encoder_norm.b,
                    c.ln_eps, ctx.pool);
    emit(ro, "enc.norm", -2, normed, g.s_enc, d, d);
  }
  // Only the patch tokens go on, normed, behind the decoder's register tokens.
  const int nreg_dec = c.dec_registers;
  layer_norm_rows(ptok, d, dec_row + nreg_dec * ld_dec, ld_dec, g.p, d, pw.encoder_norm.w,
                  pw.encoder_norm.b, c.ln_eps, ctx.pool);
  for (int r = 0; r < nreg_dec; ++r)
    std::memcpy(dec_row + r * ld_dec, pw.dec_registers + int64_t(r) * c.dec_dim,
                sizeof(float) * size_t(c.dec_dim));
  ctx.arena->reset(mark);
}

void Model::run_decoder(float* feat, const Geometry& g, const RunOptions& ro) {
  const Pi3Config& c = config().pi3;
  const Pi3Weights& pw = weights_->pi3();
  const int64_t d = c.dec_dim, ld = 2 * d;
  float* x = feat + d;  // the residual stream lives in the right half of the features
  emit(ro, "dec.tokens", -1, x, g.t * g.s, d, ld);
  BlockShape shape;
  shape.heads = c.dec_heads;
  shape.ln_eps = c.ln_eps;
  shape.qk_eps = c.qk_norm_eps;
  shape.rope = &rope2d_for(g.h, g.w, c.dec_registers, 0, int(d / c.dec_heads));
  for (int i = 0; i < c.dec_depth; ++i) {
    if (i % 2 == 1) {
      OpPartScope part(OpPart::DecoderGlobal);  // the whole block: its GEMMs and attention
      transformer_block(ctx_, pw.decoder[size_t(i)], shape, x, ld, g.t, g.s, true);
    } else {
      OpPartScope part(OpPart::DecoderFrame);
      frame_block(pw.decoder[size_t(i)], shape, x, ld, g.t, g.s, ro);
    }
    emit(ro, "dec.block." + std::to_string(i), -1, x, g.t * g.s, d, ld);
    if (i == c.dec_depth - 2) {  // kept for the 2-block concat: left half
      const int64_t rows = int64_t(g.t) * g.s;
      parallel_for(ctx_.pool, (rows + 255) / 256, [&](int64_t task, int) {
        for (int64_t r = task * 256; r < std::min(rows, task * 256 + 256); ++r)
          std::memcpy(feat + r * ld, x + r * ld, sizeof(float) * size_t(d));
      });
    }
  }
  emit(ro, "dec.concat", -1, feat, g.t * g.s, ld, ld);
}

namespace {

// projects -> blocks (RoPE2D, no QK-norm, no LayerScale) -> linear_out on the patch rows.
void head_decoder_forward(ExecContext& ctx, const HeadDecoderWeights& hw, const Pi3Config& c,
                          const RopeTable& rope, const float* feat, int64_t ld_feat, int64_t s,
                          float* out) {
  const int64_t hd = hw.projects.n(), cout = hw.linear_out.n();
  Arena::Mark mark = ctx.arena->mark();
  float* x = ctx.arena->alloc_n<float>(size_t(s * hd));
  linear_rows(ctx, feat, ld_feat, s, hw.projects, x, hd);
  BlockShape shape;
  shape.heads = c.head_heads;
  shape.ln_eps = c.ln_eps;
  shape.rope = &rope;
  for (const auto& blk : hw.blocks) transformer_block(ctx, blk, shape, x, hd, 1, s, false);
  const int64_t nreg = c.dec_registers;
  linear_rows(ctx, x + nreg * hd, hd, s - nreg, hw.linear_out, out, cout);
  ctx.arena->reset(mark);
}

}  // namespace

void Model::run_heads(const float* feat, const Geometry& g, ChunkOutput* out,
                      const RunOptions& ro) {
  const Pi3Config& c = config().pi3;
  // Looked up (and cached) here, not in the frames, which may run in parallel.
  const RopeTable& rope = rope2d_for(g.h, g.w, c.dec_registers, 0, int(c.head_dim / c.head_heads));
  const int64_t ld = 2 * c.dec_dim;
  for_each_frame(g.t, ro, [&](ExecContext& ctx, int t) {
    head_frame(ctx, rope, feat + int64_t(t) * g.s * ld, t, g, out, ro);
  });
}

void Model::head_frame(ExecContext& ctx, const RopeTable& rope, const float* fr, int t,
                       const Geometry& g, ChunkOutput* out, const RunOptions& ro) {
  const Pi3Config& c = config().pi3;
  const Pi3Weights& pw = weights_->pi3();
  const int64_t ld = 2 * c.dec_dim, hd = c.head_dim, pix = int64_t(g.height) * g.width;
  const int p = c.patch_size;
  Arena::Mark mark = ctx.arena->mark();
  float* y = ctx.arena->alloc_n<float>(size_t(g.p * std::max<int64_t>(hd, c.cam_dim)));
  float* raw = ctx.arena->alloc_n<float>(size_t(g.p * 3 * p * p));
  float* shuffled = ctx.arena->alloc_n<float>(size_t(pix * 3));

  head_decoder_forward(ctx, pw.point_decoder, c, rope, fr, ld, g.s, y);
  emit(ro, "point_decoder.out", t, y, g.p, hd, hd);
  linear_rows(ctx, y, hd, g.p, pw.point_head, raw, 3 * p * p);
  pixel_shuffle(raw, g.h, g.w, p, 3, shuffled);
  float* local = out->local_points.data() + t * pix * 3;
  for (int64_t i = 0; i < pix; ++i) {
    float z = std::exp(shuffled[3 * i + 2]);
    local[3 * i] = shuffled[3 * i] * z;
    local[3 * i + 1] = shuffled[3 * i + 1] * z;
    local[3 * i + 2] = z;
  }
  emit(ro, "local_points", t, local, pix, 3, 3);

  head_decoder_forward(ctx, pw.conf_decoder, c, rope, fr, ld, g.s, y);
  emit(ro, "conf_decoder.out", t, y, g.p, hd, hd);
  linear_rows(ctx, y, hd, g.p, pw.conf_head, raw, p * p);
  pixel_shuffle(raw, g.h, g.w, p, 1, out->conf.data() + t * pix);
  emit(ro, "conf", t, out->conf.data() + t * pix, pix, 1, 1);

  if (pw.has_camera) {
    head_decoder_forward(ctx, pw.camera_decoder, c, rope, fr, ld, g.s, y);
    emit(ro, "camera_decoder.out", t, y, g.p, c.cam_dim, c.cam_dim);
    float tr[3], r9[9];
    camera_head_forward(ctx, pw.camera_head, y, g.p, tr, r9);
    emit(ro, "camera_head.t", t, tr, 1, 3, 3);
    emit(ro, "camera_head.rot9", t, r9, 1, 9, 9);
    out->pi3_poses[size_t(t)] = make_pose(rot9_to_so3(r9), tr);
    emit(ro, "camera_poses", t, out->pi3_poses[size_t(t)].data(), 4, 4, 4);
  }
  // Pooled decoder features (loop-detection descriptor): mean over the patch tokens.
  float* pooled = out->pooled_features.data() + t * ld;
  for (int64_t j = 0; j < ld; ++j) {
    double acc = 0;
    for (int64_t r = c.dec_registers; r < g.s; ++r) acc += fr[r * ld + j];
    pooled[j] = float(acc / double(g.p));
  }
  ctx.arena->reset(mark);
}

// An upper bound of the scratch one run() holds at once (the arena rounds every allocation to
// 64 bytes; the margin covers that and the small per-frame buffers).
size_t Model::plan_arena_bytes(const Geometry& g) const {
  const Pi3Config& c = config().pi3;
  const double f = 4.0, t = g.t, s = double(g.s), chunk = double(ctx_.row_chunk);
  const double d = c.dec_dim;
  const double feat = t * s * 2 * d * f;
  auto block = [&](double rows, double width, double mlp) {
    // q/k/v + attention output of all rows, or LN scratch + MLP hidden of one chunk
    return std::max(rows * 4 * width * f + chunk * width * f,
                    chunk * width * f + chunk * mlp * f);
  };
  double phase = block(t * s, d, c.dec_mlp_dim);
  phase = std::max(phase, block(double(g.s_enc), c.enc_dim, c.enc_mlp_dim) +
                              2 * double(g.s_enc) * c.enc_dim * f + double(g.p) * c.patch_dim() * f);
  phase = std::max(phase, 2 * s * c.head_dim * f + s * 3 * c.patch_size * c.patch_size * f +
                              double(g.height) * g.width * 3 * f + block(s, c.head_dim, c.head_mlp_dim));
  if (config().has_pose_decoder) {
    const PoseDecoderConfig& pd = config().pd;
    const double m = pd.cam_tokens(), l = s + m, dp = pd.dim;
    const double z = t * l * dp * f;
    const double frame = block(std::min(t, std::max(1.0, 2 * chunk / l)) * l, dp, pd.mlp_dim);
    const double temporal = 3 * t * m * dp * f + t * l * 2 * dp * f + chunk * dp * f +
                            t * m * pd.mlp_dim * f + 2 * t * m * 8;
    phase = std::max(phase, z + std::max(frame, temporal) + t * (dp + pd.head_width) * f * 2);
  }
  return size_t(feat + phase) + (size_t(16) << 20);
}

void Model::reserve_arena(size_t bytes) {
  if (arena_->capacity() >= bytes) return;
  arena_ = std::make_unique<Arena>(bytes);  // nothing is live between runs
  ctx_.arena = arena_.get();
}

ChunkOutput Model::run(const float* frames, int t, int height, int width, const RunOptions& ro) {
  const ModelConfig& cfg = config();
  const Pi3Config& c = cfg.pi3;
  if (t <= 0) throw Error("model: a chunk needs at least one frame");
  check_frame_size("model input", {width, height}, requirements());
  Geometry g;
  g.t = t;
  g.height = height;
  g.width = width;
  g.h = height / c.patch_size;
  g.w = width / c.patch_size;
  g.p = int64_t(g.h) * g.w;
  g.s_enc = 1 + c.enc_registers + g.p;
  g.s = c.dec_registers + g.p;
  ctx_.observer = ro.observer;

  ChunkOutput out;
  out.frames = t;
  out.height = height;
  out.width = width;
  const int64_t pix = int64_t(height) * width;
  out.local_points.assign(size_t(t * pix * 3), 0.0f);
  out.conf.assign(size_t(t * pix), 0.0f);
  out.pooled_dim = 2 * c.dec_dim;
  out.pooled_features.assign(size_t(t) * size_t(out.pooled_dim), 0.0f);
  if (has_pi3_camera()) out.pi3_poses.resize(size_t(t));

  const double t0 = now_s();
  reserve_arena(plan_arena_bytes(g));
  arena_->reset();
  const int64_t ld = 2 * c.dec_dim;
  float* feat = arena_->alloc_n<float>(size_t(t * g.s * ld));
  const int64_t img_size = 3 * pix;
  // Looked up (and cached) here, not in the frames, which may run in parallel.
  const std::vector<float>& pos = pos_embed_for(g.h, g.w);
  {
    OpPartScope enc_part(OpPart::Encoder);  // op counters (bench --roofline); no-op when off
    for_each_frame(t, ro, [&](ExecContext& ctx, int f) {
      StageHook frame_hook;
      RunOptions fro = ro;
      if (ro.hook) {  // per-frame encoder stages carry the frame index
        frame_hook = [&](const std::string& n, int, const float* d, int64_t r, int64_t cols,
                         int64_t l) { (*ro.hook)(n, f, d, r, cols, l); };
        fro.hook = &frame_hook;
      }
      // The residual stream of the decoder lives in the right half of the features.
      encode_frame(ctx, frames + f * img_size, g, pos, feat + f * g.s * ld + c.dec_dim, fro);
    });
  }
  const double t1 = now_s();
  run_decoder(feat, g, ro);  // scopes per block: decoder_frame / decoder_global
  const double t2 = now_s();
  {
    OpPartScope part(OpPart::Heads);
    run_heads(feat, g, &out, ro);
  }
  const double t3 = now_s();
  if (cfg.has_pose_decoder) {
    OpPartScope part(OpPart::PoseDecoder);
    out.poses = pose_decoder(feat, ld, g, &out, ro);
  }
  const double t4 = now_s();

  const std::vector<Pose>& world = (out.poses.empty() || ro.world_from_pi3) ? out.pi3_poses
                                                                             : out.poses;
  if (!world.empty()) {
    out.world_points.resize(out.local_points.size());
    parallel_for(ctx_.pool, t, [&](int64_t f, int) {
      transform_points(world[size_t(f)], out.local_points.data() + f * pix * 3,
                       out.world_points.data() + f * pix * 3, long(pix));
    });
  }
  arena_->reset();
  arena_->consolidate();
  ctx_.observer = nullptr;
  if (ro.times) {
    ro.times->encoder = t1 - t0;
    ro.times->decoder = t2 - t1;
    ro.times->heads = t3 - t2;
    ro.times->pose_decoder = t4 - t3;
    ro.times->total = now_s() - t0;
  }
  return out;
}

std::vector<Pose> Model::run_pose_decoder(const float* features, int t, int h, int w,
                                          const RunOptions& ro) {
  const Pi3Config& c = config().pi3;
  if (!config().has_pose_decoder) throw Error(weights_->blob().path() + ": no pose decoder");
  Geometry g;
  g.t = t;
  g.h = h;
  g.w = w;
  g.height = h * c.patch_size;
  g.width = w * c.patch_size;
  g.p = int64_t(h) * w;
  g.s = c.dec_registers + g.p;
  check_frame_size("pose decoder input", {g.width, g.height}, requirements());
  ctx_.observer = ro.observer;
  arena_->reset();
  OpPartScope part(OpPart::PoseDecoder);
  auto poses = pose_decoder(features, 2 * c.dec_dim, g, nullptr, ro);
  arena_->reset();
  ctx_.observer = nullptr;
  return poses;
}

}  // namespace ffvo::model
