#include "ffvo/synth/revisits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ffvo::synth {

RevisitRecorder::RevisitRecorder(const Intrinsics& k, const RevisitOptions& opt) : k_(k), opt_(opt) {
  // About 56 samples across whatever the image size: enough for a share, cheap for n^2 pairs.
  step_ = std::max(1, (k.width + 55) / 56);
  gw_ = (k.width + step_ - 1) / step_;
  gh_ = (k.height + step_ - 1) / step_;
}

void RevisitRecorder::add_frame(const Pose& pose, const std::vector<float>& z) {
  poses_.push_back(pose);
  if (int(poses_.size()) > opt_.max_frames) return;
  std::vector<float> g(size_t(gw_) * size_t(gh_), 0.0f);
  for (int v = 0; v < gh_; ++v)
    for (int u = 0; u < gw_; ++u) {
      const size_t px = size_t(v * step_) * size_t(k_.width) + size_t(u * step_);
      if (px < z.size()) g[size_t(v) * size_t(gw_) + size_t(u)] = z[px];
    }
  grid_z_.push_back(std::move(g));
}

double RevisitRecorder::seen_share(int a, int b) const {
  const Pose& pa = poses_[size_t(a)];
  const Pose& pb = poses_[size_t(b)];
  const std::vector<float>& za = grid_z_[size_t(a)];
  const std::vector<float>& zb = grid_z_[size_t(b)];
  size_t near = 0, seen = 0;
  for (int v = 0; v < gh_; ++v)
    for (int u = 0; u < gw_; ++u) {
      const double z = zb[size_t(v) * size_t(gw_) + size_t(u)];
      if (!(z > 0) || z > opt_.near_m) continue;
      ++near;
      const double px = u * step_, py = v * step_;
      const Eigen::Vector3d cam_b((px - k_.cx) / k_.fx * z, (py - k_.cy) / k_.fy * z, z);
      const Eigen::Vector3d cam_a = pa.to_camera(pb.R * cam_b + pb.t);
      if (!(cam_a.z() > 0.1) || cam_a.z() > opt_.near_m) continue;
      const Eigen::Vector2d q = k_.project(cam_a);
      const int ua = int(std::lround(q.x() / step_)), va = int(std::lround(q.y() / step_));
      if (ua < 0 || va < 0 || ua >= gw_ || va >= gh_) continue;
      const double z_there = za[size_t(va) * size_t(gw_) + size_t(ua)];
      if (z_there > 0 && std::abs(z_there - cam_a.z()) <= opt_.depth_tol * cam_a.z()) ++seen;
    }
  return near ? double(seen) / double(near) : 0.0;
}

std::vector<RevisitPair> RevisitRecorder::pairs() const {
  std::vector<RevisitPair> out;
  const int n = int(grid_z_.size());
  if (int(poses_.size()) > opt_.max_frames) return out;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i + opt_.min_gap <= j; ++i) {
      // Cameras farther apart than two near ranges share no near sample.
      if ((poses_[size_t(i)].t - poses_[size_t(j)].t).norm() > 2 * opt_.near_m) continue;
      RevisitPair p;
      p.earlier = i;
      p.later = j;
      p.seen_by_earlier = seen_share(i, j);
      if (p.seen_by_earlier < opt_.min_overlap) continue;
      p.seen_by_later = seen_share(j, i);
      if (p.overlap() >= opt_.min_overlap) out.push_back(p);
    }
  return out;
}

std::string revisits_text(const RevisitRecorder& rec, const std::vector<RevisitPair>& pairs) {
  const RevisitOptions& o = rec.options();
  char b[256];
  std::string s = "# ffvo synth revisits 1\n";
  std::snprintf(b, sizeof b,
                "# frame pairs i < j, j - i >= %d, whose views overlap: seen_by_i = share of frame j's depth\n"
                "# samples within %.0f m that frame i renders at the same depth (within %.0f %%), seen_by_j the\n"
                "# other way round; pairs with min(seen_by_i, seen_by_j) >= %.2f\n",
                o.min_gap, o.near_m, 100 * o.depth_tol, o.min_overlap);
  s += b;
  if (rec.frames() > o.max_frames) {
    std::snprintf(b, sizeof b, "# not computed: %d frames, more than %d\n", rec.frames(), o.max_frames);
    return s + b;
  }
  s += "# i j seen_by_i seen_by_j\n";
  for (const auto& p : pairs) {
    std::snprintf(b, sizeof b, "%d %d %.3f %.3f\n", p.earlier, p.later, p.seen_by_earlier, p.seen_by_later);
    s += b;
  }
  return s;
}

}  // namespace ffvo::synth
