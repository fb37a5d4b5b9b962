// The weight-binding layer: which tensors each block needs, bound from a .ffvo blob after the
// blob has been checked against the config's schema (missing, extra or mis-shaped tensors and
// unsupported dtypes are refused with the tensor's name). GEMM weights become PackedLinear:
// zero-copy views of pre-packed blob tensors, or packed once at load from row-major ones
// (whose mapped pages are then dropped). Every other tensor is an f32 pointer into the mapping.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "ffvo/model/config.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/gemm.h"

namespace ffvo::model {

struct Linear {
  std::string name;  // prefix, e.g. "decoder.3.attn.qkv"
  PackedLinear w;    // bias inside the packed panels
  int64_t n() const { return w.n(); }
  int64_t k() const { return w.k(); }
};

struct Norm {
  const float* w = nullptr;
  const float* b = nullptr;
  bool present() const { return w != nullptr; }
};

// pre-norm transformer block; ls1/ls2 null = no LayerScale, q_norm absent = no QK-norm.
struct BlockWeights {
  std::string name;
  Norm norm1, norm2, q_norm, k_norm;
  Linear qkv, proj, fc1, fc2;
  const float* ls1 = nullptr;
  const float* ls2 = nullptr;
};

struct HeadDecoderWeights {
  Linear projects;
  std::vector<BlockWeights> blocks;
  Linear linear_out;
};

// pi3 camera_head / FFVO pose head (fc_rot 9 or 6 outputs).
struct CameraHeadWeights {
  Linear res[2][3];
  Linear more0, more2, fc_t, fc_rot;
};

struct Pi3Weights {
  float image_mean[3] = {0, 0, 0}, image_std[3] = {1, 1, 1};
  Linear patch_embed;                 // [enc_dim][3*p*p], patch vector ordered (ch, ky, kx)
  const float* cls_token = nullptr;   // [enc_dim]
  const float* pos_embed = nullptr;   // [1 + g*g][enc_dim]
  const float* enc_registers = nullptr;  // [enc_registers][enc_dim]
  std::vector<BlockWeights> encoder;
  Norm encoder_norm;
  const float* dec_registers = nullptr;  // [dec_registers][dec_dim]
  std::vector<BlockWeights> decoder;
  HeadDecoderWeights point_decoder, conf_decoder, camera_decoder;
  Linear point_head, conf_head;
  bool has_camera = false;
  CameraHeadWeights camera_head;
};

struct TemporalWeights {
  Norm norm_q, norm_kv, q_norm, k_norm, norm2;
  Linear q, kv, proj, fc1, fc2;
  const float* ls1 = nullptr;
  const float* ls2 = nullptr;
};

struct PoseDecoderWeights {
  Linear projects;
  const float* cam_embed = nullptr;  // [M][D]
  std::vector<BlockWeights> stage_frame;
  std::vector<TemporalWeights> stage_temporal;
  std::vector<BlockWeights> frame_blocks;
  Linear linear_out;
  CameraHeadWeights head;
};

// What precision the blob's GEMM weights have (for logs / the bench).
struct WeightSummary {
  size_t linear_bytes[4] = {0, 0, 0, 0};  // by WeightType
  size_t n_linear[4] = {0, 0, 0, 0};
  size_t packed_views = 0, packed_at_load = 0;
  // S8 layers requantized to narrow weights at load (runtime gemm.h: s8_narrow_preferred).
  size_t narrowed_s8 = 0;
};

class ModelWeights {
 public:
  // Opens, checks and binds. Throws ffvo::Error "<blob>: tensor '<name>': <problem>".
  explicit ModelWeights(const std::string& blob_path, ThreadPool* pool = nullptr);
  ModelWeights(const ModelWeights&) = delete;
  ModelWeights& operator=(const ModelWeights&) = delete;

  const ModelConfig& config() const { return cfg_; }
  const Pi3Weights& pi3() const { return pi3_; }
  const PoseDecoderWeights& pose() const { return pd_; }
  const Blob& blob() const { return *blob_; }
  const WeightSummary& summary() const { return summary_; }
  std::string precision() const;  // the blob's "precision" KV, or "f32"

 private:
  std::unique_ptr<Blob> blob_;
  ModelConfig cfg_;
  Pi3Weights pi3_;
  PoseDecoderWeights pd_;
  WeightSummary summary_;
};

// Checks a blob's directory against the schema of `cfg` (used by ModelWeights; exposed for
// `ffvo inspect`). Returns whether pi3's camera branch is present.
bool check_blob_against_schema(const Blob& blob, const ModelConfig& cfg);

}  // namespace ffvo::model
