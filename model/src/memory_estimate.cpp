// Mirrors Model::plan_arena_bytes term for term (the decoder features live through every
// phase; the largest phase - global attention, one encoder frame, one head frame or the pose
// decoder - comes on top), so a scheduler sees the number the process will reserve.
#include "ffvo/model/memory_estimate.h"

#include <algorithm>
#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo::model {

uint64_t plan_chunk_arena_bytes(const ModelConfig& cfg, int frames, Size2 input, int64_t row_chunk) {
  const Pi3Config& c = cfg.pi3;
  if (frames < 1) throw Error("memory estimate: a chunk needs at least one frame, got " + std::to_string(frames));
  if (input.width < c.patch_size || input.height < c.patch_size || input.width % c.patch_size ||
      input.height % c.patch_size)
    throw Error("memory estimate: network input " + std::to_string(input.width) + "x" +
                std::to_string(input.height) + " is not on the " + std::to_string(c.patch_size) +
                "-pixel patch grid");
  if (row_chunk < 1) throw Error("memory estimate: row_chunk must be positive");
  const double p = double(input.height / c.patch_size) * double(input.width / c.patch_size);
  const double s_enc = 1 + c.enc_registers + p, s = c.dec_registers + p;
  const double f = 4.0, t = frames, chunk = double(row_chunk), d = c.dec_dim;
  const double feat = t * s * 2 * d * f;
  auto block = [&](double rows, double width, double mlp) {
    return std::max(rows * 4 * width * f + chunk * width * f, chunk * width * f + chunk * mlp * f);
  };
  double phase = block(t * s, d, c.dec_mlp_dim);
  phase = std::max(phase, block(s_enc, c.enc_dim, c.enc_mlp_dim) + 2 * s_enc * c.enc_dim * f +
                              p * c.patch_dim() * f);
  phase = std::max(phase, 2 * s * c.head_dim * f + s * 3 * c.patch_size * c.patch_size * f +
                              double(input.height) * input.width * 3 * f +
                              block(s, c.head_dim, c.head_mlp_dim));
  if (cfg.has_pose_decoder) {
    const PoseDecoderConfig& pd = cfg.pd;
    const double m = pd.cam_tokens(), l = s + m, dp = pd.dim;
    const double z = t * l * dp * f;
    const double frame = block(std::min(t, std::max(1.0, 2 * chunk / l)) * l, dp, pd.mlp_dim);
    const double temporal = 3 * t * m * dp * f + t * l * 2 * dp * f + chunk * dp * f +
                            t * m * pd.mlp_dim * f + 2 * t * m * 8;
    phase = std::max(phase, z + std::max(frame, temporal) + t * (dp + pd.head_width) * f * 2);
  }
  return uint64_t(size_t(feat + phase) + (size_t(16) << 20));
}

ChunkMemoryEstimate estimate_chunk_memory(const ModelConfig& cfg, uint64_t weight_bytes, int frames,
                                          Size2 input) {
  ChunkMemoryEstimate e;
  e.weights_bytes = weight_bytes;
  e.arena_bytes = plan_chunk_arena_bytes(cfg, frames, input);
  const uint64_t t = uint64_t(frames), pix = uint64_t(input.width) * uint64_t(input.height);
  // Input (3 floats) + local points (3) + world points (3) + confidence (1) per pixel; the
  // per-frame descriptors (pooled decoder features, camera tokens) and poses per frame.
  const uint64_t per_frame = pix * 10 * 4 + uint64_t(2 * cfg.pi3.dec_dim) * 4 +
                             (cfg.has_pose_decoder ? uint64_t(cfg.pd.dim) * 4 : 0) + 2 * 16 * 8;
  e.chunk_io_bytes = t * per_frame;
  return e;
}

}  // namespace ffvo::model
