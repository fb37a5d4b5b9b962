// A similarity transform S = (s, R, t): x -> s R x + t. Chunk gauges, chunk-to-chunk
// alignments and the pose-graph nodes are all Sim(3).
#pragma once
#include <Eigen/Geometry>
#include <cmath>

namespace ffvo::postopt {

struct Sim3 {
  double s = 1.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  static Sim3 identity() { return Sim3(); }
  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return s * (R * x) + t; }
  Sim3 operator*(const Sim3& o) const { return {s * o.s, R * o.R, s * (R * o.t) + t}; }
  Sim3 inverse() const {
    Eigen::Matrix3d Rt = R.transpose();
    return {1.0 / s, Rt, -(1.0 / s) * (Rt * t)};
  }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = s * R;
    m.topRightCorner<3, 1>() = t;
    return m;
  }
  // A camera-to-world pose moved by this transform: rotation R*Rc, centre S(centre). The scale
  // acts on positions only, so the result stays a rigid pose.
  Eigen::Isometry3d apply_to_pose(const Eigen::Isometry3d& c2w) const {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = R * c2w.linear();
    out.translation() = (*this) * c2w.translation();
    return out;
  }
  bool all_finite() const { return std::isfinite(s) && R.allFinite() && t.allFinite(); }
};

// Rotation angle (radians) of a rotation matrix, robust near 0 and pi.
inline double rotation_angle(const Eigen::Matrix3d& R) {
  Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  double a = std::abs(aa.angle());
  return a > M_PI ? 2 * M_PI - a : a;
}

}  // namespace ffvo::postopt
