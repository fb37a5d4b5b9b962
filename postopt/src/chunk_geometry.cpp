#include "chunk_geometry.h"

#include <algorithm>
#include <cmath>

namespace ffvo::postopt {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(m), v.end());
  return v[m];
}

double median_point_distance(const ChunkData& c, const std::vector<size_t>& slots) {
  if (c.points.empty()) return 0;
  const size_t hw = c.pixels();
  std::vector<double> d;
  for (size_t f : slots)
    for (size_t p = 0; p < hw; p += std::max<size_t>(1, hw / 256)) {
      const float* x = &c.points[(f * hw + p) * 3];
      double r = std::sqrt(double(x[0]) * x[0] + double(x[1]) * x[1] + double(x[2]) * x[2]);
      if (std::isfinite(r) && r > 0) d.push_back(r);
    }
  return median_of(std::move(d));
}

double centre_spread(const std::vector<Eigen::Isometry3d>& poses, Eigen::Vector3d* centre) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& p : poses) m += p.translation();
  m /= double(poses.size());
  double s = 0;
  for (const auto& p : poses) s += (p.translation() - m).squaredNorm();
  if (centre) *centre = m;
  return std::sqrt(s / double(poses.size()));
}

}  // namespace ffvo::postopt
