#include "ffvo/map/synthetic_cloud.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "ffvo/runtime/error.h"

namespace ffvo::map {

namespace {

uint32_t cell_hash(double a, double b, double size) {
  const int64_t i = int64_t(std::floor(a / size)), j = int64_t(std::floor(b / size));
  uint64_t h = uint64_t(i) * 0x9E3779B97F4A7C15ULL ^ uint64_t(j) * 0xC2B2AE3D27D4EB4FULL;
  h ^= h >> 29;
  return uint32_t(h * 0xBF58476D1CE4E5B9ULL >> 40);
}

}  // namespace

Cloud synthesize_street_cloud(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& up_in,
                              size_t n_points, uint64_t seed) {
  if (!(up_in.norm() > 0)) throw Error("synthetic cloud: the up direction is zero");
  const Eigen::Vector3d up = up_in.normalized();
  std::vector<double> cum(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) cum[i] = cum[i - 1] + (path[i] - path[i - 1]).norm();
  if (path.size() < 2 || !(cum.back() > 0))
    throw Error("synthetic cloud: the trajectory needs at least two distinct positions");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Cloud c;
  c.reserve(n_points);
  for (size_t k = 0; k < n_points; ++k) {
    const double s = u01(rng) * cum.back();
    size_t i = size_t(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
    i = std::min(std::max<size_t>(i, 1), path.size() - 1);
    const double seg = cum[i] - cum[i - 1];
    const double f = seg > 0 ? (s - cum[i - 1]) / seg : 0;
    const Eigen::Vector3d o = path[i - 1] + (path[i] - path[i - 1]) * f;
    Eigen::Vector3d fwd = path[i] - path[i - 1];
    fwd -= up * up.dot(fwd);
    if (fwd.norm() < 1e-9) fwd = up.unitOrthogonal();
    fwd.normalize();
    const Eigen::Vector3d left = up.cross(fwd);
    const double kind = u01(rng);
    const double side = u01(rng) < 0.5 ? -1.0 : 1.0;
    double lat, h;  // lateral offset, height above the road
    std::array<uint8_t, 3> rgb;
    if (kind < 0.45) {  // road
      lat = (u01(rng) - 0.5) * 12.0;
      h = 0;
      const bool paint = std::abs(lat) < 0.12 && std::fmod(s, 6.0) < 3.0;
      const int grain = int(cell_hash(s, lat, 0.3) % 18);
      rgb = paint ? std::array<uint8_t, 3>{{235, 232, 220}}
                  : std::array<uint8_t, 3>{{uint8_t(78 + grain), uint8_t(80 + grain), uint8_t(86 + grain)}};
    } else if (kind < 0.8) {  // facades, with gaps between buildings
      lat = side * (9.0 + u01(rng));
      h = u01(rng) * 10.0;
      const uint32_t building = cell_hash(s + side * 1e5, 0, 25.0);
      if (building % 5 == 0) {  // a gap: the point falls on the pavement instead
        lat = side * (6.0 + 3.0 * u01(rng));
        h = 0.1;
        rgb = {{120, 118, 112}};
      } else {
        const int tone = int(building % 60);
        const bool window = std::fmod(h, 3.0) > 1.5 && std::fmod(s, 2.5) > 1.1;
        rgb = window ? std::array<uint8_t, 3>{{uint8_t(55 + tone / 3), uint8_t(75 + tone / 3), uint8_t(105 + tone / 2)}}
                     : std::array<uint8_t, 3>{{uint8_t(150 + tone), uint8_t(100 + tone / 2), uint8_t(75 + tone / 3)}};
      }
    } else {  // tree crowns: spheres of 2.5 m every 12 m
      const double slot = std::floor(s / 12.0) * 12.0 + 6.0;
      const double a = u01(rng) * 6.283185307179586, b = std::acos(2 * u01(rng) - 1);
      const double r = 2.5 * std::cbrt(u01(rng));
      lat = side * 7.0 + r * std::sin(b) * std::cos(a);
      h = 4.5 + r * std::cos(b);
      const double along = r * std::sin(b) * std::sin(a) + (slot - s);
      const int g = int(cell_hash(along + s, h, 0.5) % 50);
      rgb = {{uint8_t(40 + g / 2), uint8_t(110 + g), uint8_t(35 + g / 3)}};
      const Eigen::Vector3d p = o + fwd * along + left * lat + up * (h - 1.65);
      c.positions.push_back(p.cast<float>());
      c.colors.push_back(rgb);
      c.confidence.push_back(float(0.3 + 0.4 * u01(rng)));
      c.frame.push_back(int32_t(f < 0.5 ? i - 1 : i));
      continue;
    }
    const Eigen::Vector3d p = o + left * lat + up * (h - 1.65);
    c.positions.push_back(p.cast<float>());
    c.colors.push_back(rgb);
    c.confidence.push_back(float(std::min(1.0, 0.95 - 0.03 * std::abs(lat) - 0.2 * u01(rng))));
    c.frame.push_back(int32_t(f < 0.5 ? i - 1 : i));
  }
  return c;
}

}  // namespace ffvo::map
