#include "ffvo/map/frame_export.h"

#include <Eigen/Geometry>

namespace ffvo::map {

Cloud frame_world_cloud(const PointMapView& m, const FilterOptions& filter) {
  check_point_map(m, "frame " + std::to_string(m.frame));
  const std::vector<uint8_t> keep = keep_mask(m, filter);
  const Eigen::Matrix3d r = m.cam_to_world.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = m.cam_to_world.topRightCorner<3, 1>();
  Cloud out;
  const size_t n = size_t(m.width) * m.height;
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    const float* lp = m.local_points + i * 3;
    out.positions.push_back((r * Eigen::Vector3d(lp[0], lp[1], lp[2]) + t).cast<float>());
    if (m.rgb)
      out.colors.push_back({m.rgb[i * 3], m.rgb[i * 3 + 1], m.rgb[i * 3 + 2]});
    else
      out.colors.push_back({160, 160, 160});
    out.confidence.push_back(sigmoid(m.conf_logits[i]));
    out.frame.push_back(m.frame);
  }
  return out;
}

}  // namespace ffvo::map
