#include "ffvo/pipeline/chunk_record.h"

#include <chrono>

#include "ffvo/model/pose_gauge.h"
#include "ffvo/model/preprocess.h"
#include "ffvo/runtime/error.h"

namespace ffvo {
namespace {

Eigen::Isometry3d to_isometry(const model::Pose& p) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.linear()(r, c) = p[size_t(r * 4 + c)];
    m.translation()(r) = p[size_t(r * 4 + 3)];
  }
  return m;
}

}  // namespace

postopt::ChunkData run_chunk(model::Model& net, const std::vector<model::RgbImage>& frames,
                             const std::vector<int64_t>& ids, postopt::ChunkKind kind, int64_t id,
                             PoseHead head, bool pose_in_point_units, double* network_s) {
  if (frames.empty() || frames.size() != ids.size())
    throw Error("chunk " + std::to_string(id) + ": " + std::to_string(frames.size()) + " frames for " +
                std::to_string(ids.size()) + " frame numbers");
  std::vector<float> chw;
  for (const auto& f : frames) model::to_chw_float(f, &chw);
  const auto t0 = std::chrono::steady_clock::now();
  model::ChunkOutput out = net.run(chw.data(), int(frames.size()), frames[0].height, frames[0].width);
  if (network_s) *network_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  postopt::ChunkData d;
  d.kind = kind;
  d.id = id;
  d.frames = ids;
  const bool use_pi3 = head == PoseHead::kPi3 || out.poses.empty();
  if ((use_pi3 ? out.pi3_poses : out.poses).size() != d.frames.size())
    throw Error(head == PoseHead::kPi3 ? "the model has no pi3 camera head (--pose-head pi3)"
                                       : "the model produced no poses");
  // pi3's camera head shares the points' unit (it is trained against scale-aligned points); the
  // FFVO decoder's translations are in scene units and are brought into the points' unit here,
  // so that pose * local point is one consistent chunk (model/pose_gauge.h says why).
  std::vector<model::Pose> poses = use_pi3 ? out.pi3_poses : out.poses;
  if (!use_pi3 && pose_in_point_units) poses = model::poses_in_point_units(poses, model::ffvo_point_scale(poses, out));
  for (const auto& p : poses) d.poses.push_back(to_isometry(p));
  d.height = out.height;
  d.width = out.width;
  d.points = std::move(out.local_points);
  d.conf_logits = std::move(out.conf);
  if (!out.camera_tokens.empty()) {
    d.feature_dim = out.camera_token_dim;
    d.features = std::move(out.camera_tokens);
  } else {
    d.feature_dim = out.pooled_dim;
    d.features = std::move(out.pooled_features);
  }
  // The colours are the network's own input frames: loop closure re-runs the network from
  // them (bitwise the input it saw), and the map takes its colours from them.
  for (const auto& r : frames) d.colors.insert(d.colors.end(), r.rgb.begin(), r.rgb.end());
  return d;
}

}  // namespace ffvo
