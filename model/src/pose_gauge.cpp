// Scene-unit scale of a chunk's points (pose_gauge.h): g(beta) = mean |beta a_p + b_p| is convex
// in beta with g(0) = mean |b_p| (the camera offsets), so g = 1 has one positive root when
// g(0) < 1; bisection finds it without derivatives.
#include "ffvo/model/pose_gauge.h"

#include <algorithm>
#include <cmath>

namespace ffvo::model {

double ffvo_point_scale(const std::vector<Pose>& poses, const ChunkOutput& out, double min_conf,
                        size_t max_samples) {
  const size_t pix = size_t(out.height) * size_t(out.width);
  const size_t T = poses.size();
  if (T == 0 || pix == 0 || out.local_points.size() < T * pix * 3 || out.conf.size() < T * pix) return 0;
  const double logit_min = std::log(min_conf / (1 - min_conf));
  const size_t stride = std::max<size_t>(1, T * pix / std::max<size_t>(1, max_samples));
  const double c0[3] = {poses[0][3], poses[0][7], poses[0][11]};
  std::vector<double> a, b;  // a = R_i l (direction scaled by beta), b = t_i - c_0
  for (size_t k = 0; k < T * pix; k += stride) {
    if (!(out.conf[k] > logit_min)) continue;
    const float* l = &out.local_points[k * 3];
    if (!std::isfinite(l[0]) || !std::isfinite(l[1]) || !std::isfinite(l[2])) continue;
    const Pose& P = poses[k / pix];
    for (int r = 0; r < 3; ++r) {
      a.push_back(double(P[size_t(r * 4)]) * l[0] + double(P[size_t(r * 4 + 1)]) * l[1] +
                  double(P[size_t(r * 4 + 2)]) * l[2]);
      b.push_back(double(P[size_t(r * 4 + 3)]) - c0[r]);
    }
  }
  const size_t n = a.size() / 3;
  if (n == 0) return 0;
  auto g = [&](double beta) {
    double s = 0;
    for (size_t i = 0; i < n; ++i) {
      double x = beta * a[3 * i] + b[3 * i], y = beta * a[3 * i + 1] + b[3 * i + 1],
             z = beta * a[3 * i + 2] + b[3 * i + 2];
      s += std::sqrt(x * x + y * y + z * z);
    }
    return s / double(n);
  };
  if (!(g(0) < 1)) return 0;
  double lo = 0, hi = 1;
  for (int i = 0; i < 200 && g(hi) < 1; ++i) hi *= 2;
  if (!(g(hi) >= 1)) return 0;
  for (int i = 0; i < 60; ++i) {
    double mid = 0.5 * (lo + hi);
    (g(mid) < 1 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<Pose> poses_in_point_units(const std::vector<Pose>& poses, double beta) {
  std::vector<Pose> out = poses;
  if (!(beta > 0)) return out;
  for (Pose& p : out)
    for (int r = 0; r < 3; ++r) p[size_t(r * 4 + 3)] = float(double(p[size_t(r * 4 + 3)]) / beta);
  return out;
}

}  // namespace ffvo::model
