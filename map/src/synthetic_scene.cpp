#include "ffvo/map/synthetic_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace ffvo::map {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Slab test; returns the entry distance (> 0) or infinity.
double hit_box(const SceneBox& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = 0, t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return kInf;
      continue;
    }
    double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  return t0 > 1e-9 ? t0 : kInf;
}

double hit_plane(const ScenePlane& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double den = p.normal.dot(d);
  if (std::abs(den) < 1e-15) return kInf;
  const double t = (p.offset - p.normal.dot(o)) / den;
  return t > 1e-9 ? t : kInf;
}

void set_pixel(PointMap& m, size_t i, const Eigen::Vector3d& local, float logit,
               const std::array<uint8_t, 3>& rgb) {
  for (int a = 0; a < 3; ++a) {
    m.local_points[i * 3 + a] = float(local[a]);
    m.rgb[i * 3 + a] = rgb[a];
  }
  m.conf_logits[i] = logit;
}

// Ray direction in the camera frame for a pixel centre (unnormalised, z = 1).
Eigen::Vector3d pixel_ray(const Pinhole& c, int x, int y) {
  return {(x + 0.5 - c.cx) / c.fx, (y + 0.5 - c.cy) / c.fy, 1.0};
}

}  // namespace

PointMap render_point_map(const Scene& scene, const Pinhole& cam, const Eigen::Matrix4d& pose,
                          int32_t frame, float hit_logit) {
  PointMap m;
  m.resize(cam.width, cam.height);
  m.frame = frame;
  m.cam_to_world = pose;
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d o = pose.topRightCorner<3, 1>();
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d dl = pixel_ray(cam, x, y);
      const Eigen::Vector3d dw = r * dl;
      double best = kInf;
      std::array<uint8_t, 3> rgb{{0, 0, 0}};
      for (const ScenePlane& p : scene.planes) {
        const double t = hit_plane(p, o, dw);
        if (t < best) best = t, rgb = p.rgb;
      }
      for (const SceneBox& b : scene.boxes) {
        const double t = hit_box(b, o, dw);
        if (t < best) best = t, rgb = b.rgb;
      }
      const size_t i = size_t(y) * cam.width + x;
      // Local point = t * ray in the camera frame: depth is t because the ray has z = 1.
      if (best * dl.norm() <= scene.max_range)
        set_pixel(m, i, dl * best, hit_logit, rgb);
      else
        set_pixel(m, i, dl.normalized() * scene.max_range, -6.0f, {{0, 0, 0}});
    }
  }
  return m;
}

namespace {

// A deterministic texture of a world position: brick-like bands on facades, asphalt with
// lane paint on the road. Only the look depends on it, never the geometry.
std::array<uint8_t, 3> facade_colour(const Eigen::Vector3d& w, double height_above_road) {
  const uint64_t cell = uint64_t(int64_t(std::floor(w.x() / 6.0)) * 73856093) ^
                        uint64_t(int64_t(std::floor(w.z() / 6.0)) * 19349663);
  const int tone = int((cell * 2654435761u) >> 24) & 63;
  const bool window = std::fmod(height_above_road + 100.0, 3.0) > 1.6 &&
                      std::fmod(std::abs(w.x() + w.z()) + 100.0, 2.5) > 1.2;
  if (window) return {{uint8_t(60 + tone / 2), uint8_t(80 + tone / 2), uint8_t(110 + tone / 2)}};
  return {{uint8_t(150 + tone), uint8_t(105 + tone / 2), uint8_t(80 + tone / 3)}};
}

}  // namespace

PointMap corridor_point_map(const Pinhole& cam, const Eigen::Matrix4d& pose, int32_t frame,
                            double camera_height, double half_width, double facade_height,
                            double max_range) {
  PointMap m;
  m.resize(cam.width, cam.height);
  m.frame = frame;
  m.cam_to_world = pose;
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d o = pose.topRightCorner<3, 1>();
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d d = pixel_ray(cam, x, y);  // camera frame: y down, z forward
      double best = kInf;
      int what = -1;  // 0 road, 1 facade
      if (d.y() > 1e-9) best = camera_height / d.y(), what = 0;
      if (std::abs(d.x()) > 1e-9) {
        const double t = half_width / std::abs(d.x());
        const double h = camera_height - t * d.y();  // height above the road
        if (t < best && h >= 0 && h <= facade_height) best = t, what = 1;
      }
      const size_t i = size_t(y) * cam.width + x;
      const Eigen::Vector3d local = d * best;
      if (what < 0 || local.norm() > max_range) {
        set_pixel(m, i, d.normalized() * max_range, -6.0f, {{0, 0, 0}});
        continue;
      }
      const Eigen::Vector3d w = r * local + o;
      std::array<uint8_t, 3> rgb;
      if (what == 0) {
        const bool paint = std::abs(local.x()) < 0.12 && std::fmod(std::abs(w.x() + w.z()), 6.0) < 3.0;
        const int grain = int(uint64_t(std::llround(w.x() * 7) * 31 + std::llround(w.z() * 7)) % 17);
        rgb = paint ? std::array<uint8_t, 3>{{235, 235, 225}}
                    : std::array<uint8_t, 3>{{uint8_t(80 + grain), uint8_t(82 + grain), uint8_t(86 + grain)}};
      } else {
        rgb = facade_colour(w, camera_height - local.y());
      }
      // Confidence falls with depth the way a network's does: logit 4 near, ~0 at 60 m.
      set_pixel(m, i, local, float(4.0 - local.z() / 15.0), rgb);
    }
  }
  return m;
}

}  // namespace ffvo::map
