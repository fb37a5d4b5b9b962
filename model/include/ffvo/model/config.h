// The network's shape, read from the weight blob (KV "config", a flat JSON object with the keys
// of docs/reference.md 1.1 / 1.2), so one binary runs the full-size model and small ones.
// Defaults are the released pi3 and the full FFVO pose decoder.
#pragma once
#include <cstdint>
#include <string>

#include "ffvo/runtime/json.h"

namespace ffvo::model {

struct Pi3Config {
  int patch_size = 14;
  int pos_grid = 37;
  int enc_dim = 1024, enc_depth = 24, enc_heads = 16, enc_mlp_dim = 4096, enc_registers = 4;
  int dec_dim = 1024, dec_depth = 36, dec_heads = 16, dec_mlp_dim = 4096, dec_registers = 5;
  int head_dim = 1024, head_depth = 5, head_heads = 16, head_mlp_dim = 4096;
  int cam_dim = 512;
  float ln_eps = 1e-6f, qk_norm_eps = 1e-5f, rope_base = 100.0f;

  int patch_dim() const { return 3 * patch_size * patch_size; }  // K of the patch-embed GEMM
};

struct PoseDecoderConfig {
  int in_dim = 2048, dim = 1024, heads = 16, mlp_dim = 4096, window = 20;
  int cam_grid_h = 2, cam_grid_w = 7;
  int local_stages = 2, global_stages = 1, frame_blocks = 2;
  int head_width = 512;
  float rope_base = 1000.0f, ln_eps = 1e-6f, qk_norm_eps = 1e-5f;

  int cam_tokens() const { return cam_grid_h * cam_grid_w; }
  int stages() const { return local_stages + global_stages; }
};

struct ModelConfig {
  Pi3Config pi3;
  bool has_pose_decoder = false;
  PoseDecoderConfig pd;
};

// Reads the flat key set. Keys absent keep their defaults (the full model); unknown keys and
// values that make no sense (non-positive sizes, dims not divisible by heads, head dims the
// kernels cannot run) throw ffvo::Error prefixed with `source`. has_pose_decoder is set when
// any pd_* key is present.
ModelConfig parse_model_config(const Json& flat, const std::string& source);
Pi3Config full_pi3_config();
PoseDecoderConfig full_pose_decoder_config();

// The flat JSON of a config (the blob's "config" value); with_pd adds the pd_* keys.
Json model_config_json(const ModelConfig& cfg);

// Checks the invariants (also done by parse_model_config); throws naming `source`.
void validate_config(const ModelConfig& cfg, const std::string& source);

}  // namespace ffvo::model
