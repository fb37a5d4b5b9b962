#include "ffvo/viewer/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ffvo/runtime/error.h"
#include "ffvo/viewer/framing.h"

namespace ffvo::viewer {

namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 point_at(const PointsView& p, size_t i) {
  return {p.xyz[i * 3], p.xyz[i * 3 + 1], p.xyz[i * 3 + 2]};
}
Vec3 pose_at(const TrajectoryView& t, size_t i) {
  return {t.positions[i * 3], t.positions[i * 3 + 1], t.positions[i * 3 + 2]};
}

// Calls fn(p) for every point and trajectory pose.
template <typename Fn>
void for_each_content(const Scene& s, Fn fn) {
  for (size_t i = 0; i < s.points.count; ++i) fn(point_at(s.points, i));
  for (const TrajectoryView& t : s.trajectories)
    for (size_t i = 0; i < t.count; ++i) fn(pose_at(t, i));
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
  double mid() const { return 0.5 * (lo + hi); }
  double size() const { return hi - lo; }
};

Vec3 project_to_plane(Vec3 v, Vec3 up) { return v - up * dot(v, up); }

// The image's "north" for a top-down view: the explicit one, else the first trajectory's
// initial heading (first pose more than 1 unit from the start), else a world axis.
Vec3 default_north(const Scene& s, Vec3 up, Vec3 requested) {
  Vec3 n = project_to_plane(requested, up);
  if (norm(n) > 1e-9) return normalized(n);
  for (const TrajectoryView& t : s.trajectories) {
    if (t.count == 0) continue;
    if (t.rotations) {
      const double* r = t.rotations;
      n = project_to_plane({r[2], r[5], r[8]}, up);
      if (norm(n) > 1e-9) return normalized(n);
    }
    for (size_t i = 1; i < t.count; ++i) {
      n = project_to_plane(pose_at(t, i) - pose_at(t, 0), up);
      if (norm(n) > 1.0) return normalized(n);
    }
  }
  n = project_to_plane({0, 1, 0}, up);
  if (norm(n) < 0.3) n = project_to_plane({1, 0, 0}, up);
  return normalized(n);
}

Mat4 rows_view(Vec3 r0, Vec3 r1, Vec3 r2, Vec3 eye) {
  Mat4 m = identity4();
  const Vec3 rows[3] = {r0, r1, r2};
  for (int i = 0; i < 3; ++i) {
    m[0 * 4 + i] = rows[i].x;
    m[1 * 4 + i] = rows[i].y;
    m[2 * 4 + i] = rows[i].z;
    m[3 * 4 + i] = -dot(rows[i], eye);
  }
  return m;
}

void check_size(int width, int height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is outside 1..16384");
}

}  // namespace

Mat4 look_at(Vec3 eye, Vec3 target, Vec3 up) {
  const Vec3 f = normalized(target - eye);
  Vec3 s = cross(f, up);
  if (norm(s) < 1e-9) s = cross(f, Vec3{up.y, up.z, up.x});  // looking straight along up
  s = normalized(s);
  const Vec3 u = cross(s, f);
  return rows_view(s, u, f * -1.0, eye);
}

Mat4 perspective(double fov_y_deg, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(fov_y_deg * kPi / 360.0);
  Mat4 m{};
  m[0] = t / aspect;
  m[5] = t;
  m[10] = (f + n) / (n - f);
  m[11] = -1;
  m[14] = 2 * f * n / (n - f);
  return m;
}

Mat4 orthographic(double l, double r, double b, double t, double n, double f) {
  Mat4 m = identity4();
  m[0] = 2 / (r - l);
  m[5] = 2 / (t - b);
  m[10] = -2 / (f - n);
  m[12] = -(r + l) / (r - l);
  m[13] = -(t + b) / (t - b);
  m[14] = -(f + n) / (f - n);
  return m;
}

Camera top_down_camera(const Scene& s, const TopDownSpec& spec, int width, int height) {
  check_size(width, height);
  const Vec3 up = normalized(spec.up);
  const Vec3 north = default_north(s, up, spec.north);
  const Vec3 right = normalized(cross(north, up));
  Range rh;  // every height, so that nothing is clipped by depth
  for_each_content(s, [&](Vec3 p) { rh.add(dot(p, up)); });
  // The image is fitted to percentile bounds, so a few stray points do not shrink the map.
  Range rr, rn;
  const Bounds1 br = robust_bounds(s, right), bn = robust_bounds(s, north);
  if (br.valid) rr.add(br.lo), rr.add(br.hi), rn.add(bn.lo), rn.add(bn.hi);
  if (!(rh.size() >= 0)) rh.lo = rh.hi = 0;  // no content: heights are irrelevant
  Vec3 centre = spec.centre;
  double mpp = spec.metres_per_pixel;
  if (spec.fit) {
    if (!(rr.size() >= 0)) throw Error("top-down view: nothing to fit the view to");
    const double free = std::max(0.05, 1.0 - 2.0 * spec.margin);
    mpp = std::max({rr.size() / (width * free), rn.size() / (height * free), 1e-6});
    centre = right * rr.mid() + north * rn.mid();
  }
  if (!(mpp > 0)) throw Error("top-down view: metres per pixel must be positive");
  // The camera sits above everything and looks down; depth spans the content's heights.
  const double c_up = dot(centre, up);
  const Vec3 eye = centre + up * (rh.hi - c_up + 1.0);
  Camera c;
  c.width = width;
  c.height = height;
  c.orthographic = true;
  c.metres_per_pixel = mpp;
  c.centre = centre;
  c.view = rows_view(right, north, up, eye);
  const double hw = 0.5 * width * mpp, hh = 0.5 * height * mpp;
  c.span = height * mpp;
  c.near = 0.5;
  c.far = rh.size() + 2.0 + 1e-3 * (rh.size() + 1);
  c.proj = orthographic(-hw, hw, -hh, hh, c.near, c.far);
  return c;
}

Camera chase_camera(const Scene& s, const ChaseSpec& spec, int width, int height) {
  check_size(width, height);
  if (spec.trajectory >= s.trajectories.size())
    throw Error("chase view: there is no trajectory " + std::to_string(spec.trajectory));
  const TrajectoryView& t = s.trajectories[spec.trajectory];
  if (spec.frame >= t.count)
    throw Error("chase view: frame " + std::to_string(spec.frame) + " is past the trajectory's " +
                std::to_string(t.count) + " poses");
  const Vec3 up = normalized(s.up);
  const Vec3 p = pose_at(t, spec.frame);
  Vec3 fwd{0, 0, 0};
  if (t.rotations) {
    const double* r = t.rotations + spec.frame * 9;
    fwd = project_to_plane({r[2], r[5], r[8]}, up);
  }
  if (norm(fwd) < 1e-9 && t.count > 1) {
    const size_t a = spec.frame + 1 < t.count ? spec.frame : spec.frame - 1;
    fwd = project_to_plane(pose_at(t, a + 1) - pose_at(t, a), up);
  }
  if (norm(fwd) < 1e-9) fwd = default_north(s, up, {0, 0, 0});
  fwd = normalized(fwd);
  const double u = spec.unit > 0 ? spec.unit : scene_unit(s);
  const Vec3 eye = p - fwd * (spec.back * u) + up * (spec.above * u);
  const Vec3 focus = p + fwd * (spec.ahead * u);
  Camera c;
  c.width = width;
  c.height = height;
  c.view = look_at(eye, focus, up);
  c.span = 2 * norm(p - eye) * std::tan(spec.fov_y_deg * kPi / 360.0);
  c.near = 0.01 * u;
  c.far = std::max(2000.0 * u, 4 * robust_extent(s));
  c.proj = perspective(spec.fov_y_deg, double(width) / height, c.near, c.far);
  return c;
}

OrbitSpec orbit_fit(const Scene& s) {
  OrbitSpec o;
  const Bounds1 bx = robust_bounds(s, {1, 0, 0}), by = robust_bounds(s, {0, 1, 0}), bz = robust_bounds(s, {0, 0, 1});
  if (!bx.valid) return o;
  Range rx, ry, rz;
  rx.add(bx.lo), rx.add(bx.hi), ry.add(by.lo), ry.add(by.hi), rz.add(bz.lo), rz.add(bz.hi);
  o.target = {rx.mid(), ry.mid(), rz.mid()};
  const double radius = 0.5 * std::sqrt(rx.size() * rx.size() + ry.size() * ry.size() +
                                        rz.size() * rz.size());
  // The bounding sphere fills the view's height; a flat map seen obliquely still fits.
  o.distance = 0.8 * radius / std::tan(o.fov_y_deg * kPi / 360.0);
  if (!(o.distance > 0)) o.distance = scene_unit(s);  // a single point or pose
  return o;
}

Camera orbit_camera(const Scene& s, const OrbitSpec& spec, int width, int height) {
  check_size(width, height);
  if (!(spec.distance > 0)) throw Error("orbit view: distance must be positive");
  const Vec3 up = normalized(s.up);
  const Vec3 e1 = default_north(s, up, {0, 0, 0});
  const Vec3 e2 = cross(up, e1);
  const double yaw = spec.yaw_deg * kPi / 180, pitch = spec.pitch_deg * kPi / 180;
  const Vec3 dir = e1 * (std::cos(pitch) * std::cos(yaw)) + e2 * (std::cos(pitch) * std::sin(yaw)) +
                   up * std::sin(pitch);
  Camera c;
  c.width = width;
  c.height = height;
  c.view = look_at(spec.target + dir * spec.distance, spec.target, up);
  c.span = 2 * spec.distance * std::tan(spec.fov_y_deg * kPi / 360.0);
  c.near = spec.distance * 1e-3;
  c.far = spec.distance * 100.0;
  c.proj = perspective(spec.fov_y_deg, double(width) / height, c.near, c.far);
  return c;
}

size_t count_visible(const Scene& s, const Camera& c, size_t stop_at) {
  const Mat4 m = c.view_proj();
  size_t n = 0;
  auto inside = [&](Vec3 p) {
    const auto q = transform(m, p);
    const double w = q[3];
    return w > 0 && std::abs(q[0]) <= w && std::abs(q[1]) <= w && std::abs(q[2]) <= w;
  };
  for (const TrajectoryView& t : s.trajectories)
    for (size_t i = 0; i < t.count && n < stop_at; ++i) n += inside(pose_at(t, i));
  for (size_t i = 0; i < s.points.count && n < stop_at; ++i) n += inside(point_at(s.points, i));
  return n;
}

}  // namespace ffvo::viewer
