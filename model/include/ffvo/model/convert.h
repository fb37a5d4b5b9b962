// safetensors checkpoint(s) -> .ffvo blob (`ffvo convert`). Every tensor name and shape is
// checked against the config's schema first (missing, extra, duplicate or mis-shaped tensors
// are refused with the tensor's name), then GEMM weights are stored in the requested precision
// (optionally pre-packed for zero-copy loading) and everything else as f32.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/model/config.h"
#include "ffvo/model/run_defaults.h"
#include "ffvo/runtime/json.h"

namespace ffvo::model {

enum class Precision { F32, BF16, F16, Int8 };
bool parse_precision(const std::string& s, Precision* out);  // f32 | bf16 | f16 | int8
const char* precision_name(Precision p);

struct ConvertOptions {
  Precision precision = Precision::F32;
  bool packed = false;  // store GEMM weights in the runtime's packed layout (zero-copy load)
  // int8 only: GEMM layers whose name starts with one of these stay 16-bit (bf16). Empty =
  // default_int8_keep_16bit().
  std::vector<std::string> keep_16bit;
  bool keep_16bit_given = false;
  std::string config_path;  // flat JSON file overriding the checkpoints' metadata
  bool drop_pi3_camera = false;  // leave pi3's camera branch out of the blob
  // The settings the model was trained for, stored as KV metadata (run_defaults.h); unset
  // fields are left out of the blob.
  RunDefaults run_defaults;
};

// Layers kept out of int8 by default (spec/runtime.md 3.3: the first and last layers are the
// most sensitive; docs/model.md records the sensitivity evidence).
std::vector<std::string> default_int8_keep_16bit();

// Storage chosen for one GEMM layer ("f32", "bf16", "f16", "s8"). Heads after the decoders
// (point/conf projections, camera-head MLPs) are f32 in every mode (spec/pi3.md 7).
std::string layer_format(const std::string& layer, Precision p, const ConvertOptions& opts);

struct ConvertResult {
  ModelConfig config;
  size_t n_tensors = 0;
  uint64_t bytes = 0;
  Json recipe;  // {"layer": "format", ...}
};

// pose_path may be empty. The config comes from --config, else the files' "ffvo_config"
// metadata (merged), else the full model.
ConvertResult convert_checkpoint(const std::string& in_path, const std::string& pose_path,
                                 const std::string& out_path, const ConvertOptions& opts);

}  // namespace ffvo::model
