// Per-layer quantization sensitivity (`ffvo quantize`): the f32 model runs on real or synthetic
// frames; at every GEMM the same input rows also go through that one layer quantized as the
// converter would store it (s8 per channel + per-token u8 activations, or bf16 / f16), and
// the two outputs are compared (cosine, max abs/rel error, rmse), accumulated over all calls
// of the layer. It isolates each layer's own error, which is what choosing the 16-bit layers
// needs (spec/runtime.md 3.3). End-to-end rows compare the outputs of the fully converted
// model against f32.
#pragma once
#include <string>
#include <vector>

#include "ffvo/model/convert.h"
#include "ffvo/model/model.h"
#include "ffvo/quant/sensitivity.h"

namespace ffvo::model {

struct SensitivityInput {
  std::vector<float> frames;  // (T, 3, H, W) in [0,1]
  int t = 0, height = 0, width = 0;
};

// Smooth moving colour patterns (deterministic), for when no frames are given.
SensitivityInput synthetic_frames(int t, int height, int width, uint32_t seed = 1);

// f32_model must have been loaded from an unpacked f32 blob (the reference weights).
// `format_of(layer)` is the storage the converter would use ("s8", "bf16", "f16", "f32").
quant::SensitivityReport layer_sensitivity(Model& f32_model, const SensitivityInput& in,
                                           Precision p, const ConvertOptions& opts);

// Adds output rows ("out.local_points", "out.conf", "out.world_points", "out.poses",
// "out.pi3_poses") comparing two runs.
void add_output_rows(quant::SensitivityReport* rep, const std::string& format,
                     const ChunkOutput& ref, const ChunkOutput& test);

}  // namespace ffvo::model
