#include "ffvo/map/synthetic_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "ffvo/runtime/error.h"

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

StreetWorld::StreetWorld(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& up,
                         double half_width, double facade_height, double segment)
    : facade_height_(facade_height), cell_(20.0) {
  if (!(up.norm() > 0)) throw Error("street world: the up direction is zero");
  up_ = up.normalized();
  e1_ = up_.unitOrthogonal();
  e2_ = up_.cross(e1_);
  std::vector<double> cum(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) cum[i] = cum[i - 1] + (path[i] - path[i - 1]).norm();
  if (path.size() < 2 || !(cum.back() > 0))
    throw Error("street world: the trajectory needs at least two distinct positions");
  // Ground-plane grid over the path's extent, for "is a path point near" and panel lookup.
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Eigen::Vector3d& p : path) {
    x0 = std::min(x0, p.dot(e1_)), x1 = std::max(x1, p.dot(e1_));
    y0 = std::min(y0, p.dot(e2_)), y1 = std::max(y1, p.dot(e2_));
  }
  const double pad = 3 * cell_;
  ox_ = x0 - pad, oy_ = y0 - pad;
  nx_ = int64_t((x1 - x0 + 2 * pad) / cell_) + 1;
  ny_ = int64_t((y1 - y0 + 2 * pad) / cell_) + 1;
  if (nx_ * ny_ > 50000000) throw Error("street world: the trajectory spans too large an area");
  cells_.assign(size_t(nx_ * ny_), {});
  std::vector<std::vector<uint32_t>> path_cells(size_t(nx_ * ny_));
  auto cell_of = [&](const Eigen::Vector3d& p, int64_t* cx, int64_t* cy) {
    *cx = std::min(nx_ - 1, std::max<int64_t>(0, int64_t((p.dot(e1_) - ox_) / cell_)));
    *cy = std::min(ny_ - 1, std::max<int64_t>(0, int64_t((p.dot(e2_) - oy_) / cell_)));
  };
  for (size_t i = 0; i < path.size(); ++i) {
    int64_t cx, cy;
    cell_of(path[i], &cx, &cy);
    path_cells[size_t(cy * nx_ + cx)].push_back(uint32_t(i));
  }
  auto near_path = [&](const Eigen::Vector3d& q, double radius) {
    int64_t cx, cy;
    cell_of(q, &cx, &cy);
    for (int64_t y = std::max<int64_t>(0, cy - 1); y <= std::min(ny_ - 1, cy + 1); ++y)
      for (int64_t x = std::max<int64_t>(0, cx - 1); x <= std::min(nx_ - 1, cx + 1); ++x)
        for (uint32_t i : path_cells[size_t(y * nx_ + x)]) {
          const Eigen::Vector3d d = path[i] - q;
          if ((d - up_ * up_.dot(d)).norm() < radius) return true;
        }
    return false;
  };
  auto at = [&](double s) {
    size_t i = size_t(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
    i = std::min(std::max<size_t>(i, 1), path.size() - 1);
    const double seg = cum[i] - cum[i - 1];
    const double f = seg > 0 ? (s - cum[i - 1]) / seg : 0;
    return Eigen::Vector3d(path[i - 1] + (path[i] - path[i - 1]) * f);
  };
  const double camera_height = 1.65;
  for (double s = 0; s + segment <= cum.back(); s += segment) {
    const Eigen::Vector3d a = at(s), b = at(s + segment);
    Eigen::Vector3d dir = (b - a) - up_ * up_.dot(b - a);
    if (dir.norm() < 1e-6) continue;
    dir.normalize();
    const Eigen::Vector3d left = up_.cross(dir);
    for (double side : {-1.0, 1.0}) {
      Panel p;
      p.p0 = a + left * (side * half_width) - up_ * camera_height;
      p.p1 = b + left * (side * half_width) - up_ * camera_height;
      if (near_path(p.p0, half_width - 1) || near_path(p.p1, half_width - 1) ||
          near_path(0.5 * (p.p0 + p.p1), half_width - 1))
        continue;
      p.normal = (p.p1 - p.p0).cross(up_).normalized();
      int64_t cx, cy;
      cell_of(0.5 * (p.p0 + p.p1), &cx, &cy);
      cells_[size_t(cy * nx_ + cx)].push_back(uint32_t(panels_.size()));
      panels_.push_back(p);
    }
  }
}

PointMap StreetWorld::render(const Pinhole& cam, const Eigen::Matrix4d& pose, int32_t frame,
                             double camera_height, double max_range) const {
  PointMap m;
  m.resize(cam.width, cam.height);
  m.frame = frame;
  m.cam_to_world = pose;
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d o = pose.topRightCorner<3, 1>();
  // The panels that can be within range and are not wholly behind the camera.
  std::vector<const Panel*> near;
  const int64_t cx = int64_t((o.dot(e1_) - ox_) / cell_), cy = int64_t((o.dot(e2_) - oy_) / cell_);
  const int64_t reach = int64_t(std::ceil(max_range / cell_)) + 1;
  for (int64_t y = std::max<int64_t>(0, cy - reach); y <= std::min(ny_ - 1, cy + reach); ++y)
    for (int64_t x = std::max<int64_t>(0, cx - reach); x <= std::min(nx_ - 1, cx + reach); ++x)
      for (uint32_t i : cells_[size_t(y * nx_ + x)]) {
        const Panel& p = panels_[i];
        if (((p.p0 - o).dot(r.col(2)) > 0 || (p.p1 - o).dot(r.col(2)) > 0) &&
            std::min((p.p0 - o).norm(), (p.p1 - o).norm()) < max_range + 15)
          near.push_back(&p);
      }
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d d = pixel_ray(cam, x, y);  // camera frame, z = 1
      const Eigen::Vector3d dw = r * d;
      const double du = dw.dot(up_);
      double best = kInf;
      const Panel* hit = nullptr;
      if (du < -1e-9) best = camera_height / -du;  // the level road below this camera
      for (const Panel* p : near) {
        const double den = p->normal.dot(dw);
        if (std::abs(den) < 1e-12) continue;
        const double t = p->normal.dot(p->p0 - o) / den;
        if (!(t > 0 && t < best)) continue;
        const Eigen::Vector3d q = o + dw * t - p->p0;
        const Eigen::Vector3d e = p->p1 - p->p0;
        const double s = q.dot(e) / e.squaredNorm(), h = q.dot(up_);
        if (s >= 0 && s <= 1 && h >= 0 && h <= facade_height_) best = t, hit = p;
      }
      const size_t i = size_t(y) * cam.width + x;
      const Eigen::Vector3d local = d * best;
      if (!(best < kInf) || local.norm() > max_range) {
        set_pixel(m, i, d.normalized() * max_range, -6.0f, {{0, 0, 0}});
        continue;
      }
      const Eigen::Vector3d w = dw * best + o;
      std::array<uint8_t, 3> rgb;
      if (!hit) {
        const int grain = int(uint64_t(std::llround(w.dot(e1_) * 7) * 31 + std::llround(w.dot(e2_) * 7)) % 17);
        rgb = {{uint8_t(80 + grain), uint8_t(82 + grain), uint8_t(86 + grain)}};
      } else {
        rgb = facade_colour(w, (w - hit->p0).dot(up_));
      }
      set_pixel(m, i, local, float(4.0 - local.z() / 8.0), rgb);
    }
  }
  return m;
}

}  // namespace ffvo::map
