#include "ffvo/viewer/framing.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace ffvo::viewer {

namespace {
constexpr size_t kSample = 200000;
Vec3 pose_at(const TrajectoryView& t, size_t i) {
  return {t.positions[i * 3], t.positions[i * 3 + 1], t.positions[i * 3 + 2]};
}
}  // namespace

Bounds1 robust_bounds(const Scene& s, Vec3 axis, double q) {
  Bounds1 b;
  const size_t n = s.points.count;
  if (n) {
    const size_t step = std::max<size_t>(1, n / kSample);
    std::vector<double> v;
    v.reserve(n / step + 1);
    for (size_t i = 0; i < n; i += step) {
      const float* p = s.points.xyz + i * 3;
      v.push_back(p[0] * axis.x + p[1] * axis.y + p[2] * axis.z);
    }
    const size_t k_lo = size_t(q * double(v.size() - 1)), k_hi = v.size() - 1 - k_lo;
    std::nth_element(v.begin(), v.begin() + k_lo, v.end());
    b.lo = v[k_lo];
    std::nth_element(v.begin(), v.begin() + k_hi, v.end());
    b.hi = v[k_hi];
    b.valid = true;
  }
  for (const TrajectoryView& t : s.trajectories)
    for (size_t i = 0; i < t.count; ++i) {
      const double d = dot(pose_at(t, i), axis);
      if (!b.valid) b.lo = b.hi = d, b.valid = true;
      b.lo = std::min(b.lo, d), b.hi = std::max(b.hi, d);
    }
  return b;
}

double robust_extent(const Scene& s) {
  const Bounds1 x = robust_bounds(s, {1, 0, 0}), y = robust_bounds(s, {0, 1, 0}), z = robust_bounds(s, {0, 0, 1});
  if (!x.valid) return 0;
  return std::sqrt(x.size() * x.size() + y.size() * y.size() + z.size() * z.size());
}

double scene_unit(const Scene& s) {
  if (!s.trajectories.empty() && s.trajectories[0].count > 1) {
    const TrajectoryView& t = s.trajectories[0];
    std::vector<double> steps;
    for (size_t i = 1; i < t.count; ++i) steps.push_back(norm(pose_at(t, i) - pose_at(t, i - 1)));
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    const double med = steps[steps.size() / 2];
    if (med > 0 && std::isfinite(med)) return 10 * med;
  }
  const double e = robust_extent(s);
  return e > 0 ? e / 20 : 1.0;
}

float auto_point_size(const Scene& s, const Camera& c, size_t drawn, float max_size) {
  const size_t n = s.points.count;
  if (!n || !drawn || c.width < 1 || c.height < 1) return 1;
  const Mat4 m = c.view_proj();
  const int cw = (c.width + 7) / 8, ch = (c.height + 7) / 8;
  std::vector<uint8_t> occupied(size_t(cw) * ch, 0);
  const size_t step = std::max<size_t>(1, n / kSample);
  size_t sampled = 0, inside = 0, cells = 0;
  for (size_t i = 0; i < n; i += step, ++sampled) {
    const float* p = s.points.xyz + i * 3;
    const auto q = transform(m, {p[0], p[1], p[2]});
    if (!(q[3] > 0) || std::abs(q[0]) > q[3] || std::abs(q[1]) > q[3] || std::abs(q[2]) > q[3]) continue;
    ++inside;
    const int x = std::min(cw - 1, int((q[0] / q[3] * 0.5 + 0.5) * c.width) / 8);
    const int y = std::min(ch - 1, int((q[1] / q[3] * 0.5 + 0.5) * c.height) / 8);
    uint8_t& o = occupied[size_t(y) * cw + x];
    cells += !o;
    o = 1;
  }
  if (!inside || !cells) return 1;
  // Points drawn per occupied pixel; a sample leaves cells empty that all points would fill,
  // so this errs towards larger points only when the sample is sparse too.
  const double per_pixel = double(drawn) * double(inside) / double(sampled) / (double(cells) * 64.0);
  const double size = std::sqrt(0.5 / std::max(per_pixel, 1e-9));
  return float(std::clamp(std::round(size), 1.0, double(max_size)));
}

}  // namespace ffvo::viewer
