// The FFVO network on one chunk of T frames: pi3 backbone (encoder, decoder, point and
// confidence heads, and pi3's camera head when the blob holds it) + the FFVO pose decoder.
//
//   ffvo::model::Model net("model.ffvo");
//   ChunkOutput out = net.run(frames_chw, T, H, W);   // frames: (T, 3, H, W) RGB in [0,1]
//
// Memory stays bounded at T = 120 (518x154): the encoder and the heads stream frame by frame,
// global attention is the runtime's flash kernel, MLP hidden layers are chunked over tokens,
// and all scratch comes from one Arena that is reused across calls (docs/model.md).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ffvo/model/config.h"
#include "ffvo/model/layers.h"
#include "ffvo/model/preprocess.h"
#include "ffvo/model/rotation.h"
#include "ffvo/model/weights.h"

namespace ffvo::model {

struct ModelOptions {
  int threads = 0;  // 0: the global pool (FFVO_THREADS or the affinity count)
  // Attention precision: "auto" = f32 for an f32 blob; for quantized blobs bf16 where it is
  // the fast kernel (runtime/attention.h: attention_bf16_fast), else f32. "int8": q.k^T in
  // int8 (SageAttention-style, runtime/attention.h), only when asked for.
  std::string attention = "auto";
  // Encoder and heads one frame per thread (each frame's work single-threaded, in its own
  // scratch arena) instead of every op split over the threads: the per-frame ops of small
  // networks are too short to split well. Results are bitwise the same either way. The
  // environment variable FFVO_FRAME_PARALLEL=0 turns it off.
  bool frame_parallel = true;
};

// Whether s is a value ModelOptions::attention takes (auto, f32, bf16, int8), and those values
// joined by sep: the one list the model's and the CLI's checks and messages are made from.
bool is_attention_option(const std::string& s);
std::string attention_options(const char* sep);

// Stage outputs for fidelity tests, named as the reference's stages (docs/reference.md):
// frame >= 0: one frame's rows; frame < 0: all frames of the chunk (rows = T * per-frame rows).
using StageHook = std::function<void(const std::string& stage, int frame, const float* data,
                                     int64_t rows, int64_t cols, int64_t ld)>;

// Wall time of the parts of one run() (seconds), for benchmarks.
struct StageTimes {
  double encoder = 0, decoder = 0, heads = 0, pose_decoder = 0, total = 0;
};

struct RunOptions {
  StageTimes* times = nullptr;
  const StageHook* hook = nullptr;
  const LinearObserver* observer = nullptr;  // sees every GEMM (sensitivity report)
  bool world_from_pi3 = false;  // world points from pi3's camera head even when FFVO poses exist
};

struct ChunkOutput {
  int frames = 0, height = 0, width = 0;
  std::vector<float> local_points;  // [T][H][W][3], camera frame (OpenCV), z = depth > 0
  std::vector<float> conf;          // [T][H][W] logits
  // [T][H][W][3] = pose · local (FFVO poses, else pi3's), as the reference composes it. With FFVO
  // poses the two factors are in different units; pose_gauge.h brings the poses into the points'.
  std::vector<float> world_points;
  std::vector<Pose> poses;          // FFVO, camera-to-world, scene units; empty without a pose decoder
  std::vector<Pose> pi3_poses;      // pi3 camera head; empty when the blob has none
  // Per-frame descriptors for loop detection: the mean camera token c̄_t (T x pd_dim; empty
  // without a pose decoder) and the decoder features averaged over the patch tokens
  // (T x 2*dec_dim).
  std::vector<float> camera_tokens;
  std::vector<float> pooled_features;
  int camera_token_dim = 0, pooled_dim = 0;
};

class Model {
 public:
  explicit Model(const std::string& blob_path, const ModelOptions& opts = {});
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  const ModelConfig& config() const { return weights_->config(); }
  const ModelWeights& weights() const { return *weights_; }
  FrameRequirements requirements() const;
  bool has_pose_decoder() const { return config().has_pose_decoder; }
  bool has_pi3_camera() const { return weights_->pi3().has_camera; }
  AttnPrecision attention_precision() const { return ctx_.attn; }
  size_t arena_high_water() const { return arena_->high_water(); }
  size_t arena_capacity() const { return arena_->capacity(); }

  // frames: (T, 3, H, W) float RGB in [0,1] (no normalisation: the model does it).
  // Throws ffvo::Error for sizes that are not multiples of the patch or too small for the
  // camera-token grid.
  ChunkOutput run(const float* frames, int t, int height, int width, const RunOptions& ro = {});

  // The pose decoder alone on decoder features (T, S, 2*dec_dim) (tests, ablations).
  std::vector<Pose> run_pose_decoder(const float* features, int t, int h, int w,
                                     const RunOptions& ro = {});

 private:
  struct Geometry {
    int t = 0, height = 0, width = 0, h = 0, w = 0;
    int64_t p = 0;      // patch tokens per frame
    int64_t s_enc = 0;  // encoder tokens per frame: CLS + registers + patches
    int64_t s = 0;      // decoder tokens per frame: registers + patches
  };
  void encode_frame(ExecContext& ctx, const float* img, const Geometry& g,
                    const std::vector<float>& pos, float* dec_row, const RunOptions& ro);
  void head_frame(ExecContext& ctx, const RopeTable& rope, const float* fr, int t,
                  const Geometry& g, ChunkOutput* out, const RunOptions& ro);
  // How many of t frames run one per thread (whole rounds of the pool's threads): 0 unless
  // enabled, the pool has threads to spare and no hook or observer watches the run.
  int parallel_frames(int t, const RunOptions& ro) const;
  // fn(ctx, f) for f < n, one frame per thread, each with a serial context and its own arena.
  void run_parallel_frames(int n, const std::function<void(ExecContext&, int)>& fn);
  // fn(ctx, f) for every frame f < t: parallel_frames(t) of them one per thread, the rest in
  // order on the model's (op-parallel) context.
  void for_each_frame(int t, const RunOptions& ro,
                      const std::function<void(ExecContext&, int)>& fn);
  // A frame-attention block on t frames of `rows` rows each (row stride ldx), per frame.
  void frame_block(const BlockWeights& w, const BlockShape& shape, float* x, int64_t ldx, int t,
                   int64_t rows, const RunOptions& ro);
  void run_decoder(float* feat, const Geometry& g, const RunOptions& ro);
  void run_heads(const float* feat, const Geometry& g, ChunkOutput* out, const RunOptions& ro);
  std::vector<Pose> pose_decoder(const float* feat, int64_t ld_feat, const Geometry& g,
                                 ChunkOutput* out, const RunOptions& ro);
  const std::vector<float>& pos_embed_for(int h, int w);
  const RopeTable& rope2d_for(int h, int w, int n_before, int n_after, int head_dim);
  // 1-D temporal table: rows = t * per_frame, row r at position r / per_frame.
  const RopeTable& rope1d_for(int t, int per_frame, int head_dim);
  size_t plan_arena_bytes(const Geometry& g) const;
  void reserve_arena(size_t bytes);
  void temporal_block(const TemporalWeights& w, float* z, const Geometry& g, int window);

  std::unique_ptr<ModelWeights> weights_;
  std::unique_ptr<ThreadPool> own_pool_;
  // Replaced by one block of the planned size when a larger chunk shape arrives, so the first
  // pass does not spread its scratch over many blocks (peak RSS).
  std::unique_ptr<Arena> arena_;
  ExecContext ctx_;
  bool frame_parallel_ = true;
  std::vector<std::unique_ptr<Arena>> frame_arenas_;  // one per pool thread, for for_each_frame
  std::map<std::pair<int, int>, std::vector<float>> pos_cache_;
  std::map<std::array<int, 5>, RopeTable> rope_cache_;
};

}  // namespace ffvo::model
