#include "ffvo/map/point_map.h"

#include <Eigen/Dense>
#include <cmath>

#include "ffvo/runtime/error.h"

namespace ffvo::map {

void PointMap::resize(int w, int h) {
  width = w;
  height = h;
  const size_t n = size_t(w) * size_t(h);
  local_points.assign(n * 3, 0.0f);
  conf_logits.assign(n, 0.0f);
  rgb.assign(n * 3, 0);
}

PointMapView PointMap::view() const {
  PointMapView v;
  v.width = width;
  v.height = height;
  v.frame = frame;
  v.local_points = local_points.data();
  v.conf_logits = conf_logits.data();
  v.rgb = rgb.empty() ? nullptr : rgb.data();
  v.cam_to_world = cam_to_world;
  return v;
}

void check_point_map(const PointMapView& m, const std::string& what) {
  if (m.width <= 0 || m.height <= 0)
    throw Error(what + ": point map size " + std::to_string(m.width) + "x" +
                std::to_string(m.height) + " is not positive");
  if (!m.local_points || !m.conf_logits)
    throw Error(what + ": point map lacks local points or confidence");
  if (!m.cam_to_world.allFinite()) throw Error(what + ": camera-to-world pose is not finite");
  const Eigen::Matrix3d r = m.cam_to_world.topLeftCorner<3, 3>();
  const double scale = std::cbrt(r.determinant());
  if (!(scale > 1e-9)) throw Error(what + ": camera-to-world rotation is singular or mirrored");
  const Eigen::Matrix3d rn = r / scale;
  if ((rn.transpose() * rn - Eigen::Matrix3d::Identity()).norm() > 1e-3)
    throw Error(what + ": camera-to-world rotation is not a rotation (times a scale)");
  if (m.cam_to_world.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw Error(what + ": camera-to-world pose's last row is not 0 0 0 1");
}

}  // namespace ffvo::map
