// The tensors a config implies: names (pi3 key layout exactly as spec/pi3_state_dict.tsv for the
// full config; pose decoder as docs/reference.md 2), shapes, and each tensor's role. The
// converter checks a checkpoint against it and the model checks a blob against it, so a
// missing, extra or mis-shaped tensor is refused with its name before anything runs.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/model/config.h"

namespace ffvo::model {

enum class TensorRole : uint8_t {
  Linear,  // a GEMM weight [N][K] (patch embed: [N][3][p][p]); may be stored 16-bit / int8 / packed
  Vector,  // everything else (biases, norms, LayerScale, tokens, buffers): always f32 in a blob
};

struct ExpectedTensor {
  std::string name;
  std::vector<int64_t> shape;
  TensorRole role = TensorRole::Vector;
  bool optional = false;  // tolerated when absent (pose decoder aux head)
};

// Forward-execution order. with_camera: include pi3's camera_decoder + camera_head (the
// ablation baseline; a released pi3 checkpoint always has them, an FFVO blob may drop them).
std::vector<ExpectedTensor> pi3_schema(const Pi3Config& c, bool with_camera = true);
// Names carry the "pose_decoder." prefix; aux_head.* entries are optional.
std::vector<ExpectedTensor> pose_decoder_schema(const PoseDecoderConfig& c);
std::vector<ExpectedTensor> model_schema(const ModelConfig& c, bool with_camera);

// Prefix of pi3's camera branch tensors ("camera_decoder." / "camera_head.").
bool is_pi3_camera_tensor(const std::string& name);
bool is_pose_aux_tensor(const std::string& name);

std::string shape_string(const std::vector<int64_t>& shape);  // "[3072, 1024]"

}  // namespace ffvo::model
