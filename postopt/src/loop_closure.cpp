// Loop measurement and the cross-end geometric check.
#include "ffvo/postopt/loop_closure.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// The confidence a pixel needs to count: 0.5, or the loop chunk's median confidence when that is
// lower. An under-confident network (the shipped small model: median sigmoid ~0.06, none above
// 0.5) would otherwise leave no pixel to check, and every loop would read "not co-visible".
double confident_level(const ChunkData& c) {
  std::vector<float> s;
  for (size_t i = 0; i < c.conf_logits.size(); i += 7)
    if (std::isfinite(c.conf_logits[i])) s.push_back(c.conf_logits[i]);
  if (s.empty()) return 0.5;
  std::nth_element(s.begin(), s.begin() + long(s.size() / 2), s.end());
  return std::min(0.5, sigmoid(s[s.size() / 2]));
}

// Pinhole intrinsics of one frame, fitted by least squares to its local point map
// (u = fx x/z + cx, v = fy y/z + cy over confident pixels). False when under-determined.
struct Intrinsics { double fx, fy, cx, cy; };
bool fit_intrinsics(const ChunkData& c, size_t f, double level, Intrinsics* K) {
  const size_t W = size_t(c.width), hw = c.pixels();
  double sxx = 0, sx = 0, sxu = 0, su = 0, syy = 0, sy = 0, syv = 0, sv = 0, n = 0;
  for (size_t p = 0; p < hw; ++p) {
    const float* x = &c.points[(f * hw + p) * 3];
    if (!(x[2] > 0) || !std::isfinite(x[0]) || !std::isfinite(x[1]) || sigmoid(c.conf_logits[f * hw + p]) < level) continue;
    double a = x[0] / x[2], b = x[1] / x[2], u = double(p % W) + 0.5, v = double(p / W) + 0.5;
    sxx += a * a; sx += a; sxu += a * u; su += u;
    syy += b * b; sy += b; syv += b * v; sv += v;
    n += 1;
  }
  double dx = n * sxx - sx * sx, dy = n * syy - sy * sy;
  if (n < 10 || !(dx > 1e-12) || !(dy > 1e-12)) return false;
  K->fx = (n * sxu - sx * su) / dx;
  K->cx = (su - K->fx * sx) / n;
  K->fy = (n * syv - sy * sv) / dy;
  K->cy = (sv - K->fy * sy) / n;
  return std::isfinite(K->fx) && std::isfinite(K->fy) && K->fx > 0 && K->fy > 0;
}

}  // namespace

std::vector<int64_t> window_around(const std::vector<int64_t>& frames, int64_t centre, int size) {
  if (frames.empty()) return {};
  size_t n = frames.size(), w = std::min(n, size_t(std::max(1, size)));
  size_t pos = size_t(std::lower_bound(frames.begin(), frames.end(), centre) - frames.begin());
  pos = std::min(pos, n - 1);
  size_t start = pos >= w / 2 ? pos - w / 2 : 0;
  start = std::min(start, n - w);
  return std::vector<int64_t>(frames.begin() + long(start), frames.begin() + long(start + w));
}

double cross_end_consistency(const ChunkData& L, const std::vector<int64_t>& first,
                             const std::vector<int64_t>& second, int min_pixels) {
  std::map<int64_t, size_t> slot;
  for (size_t i = 0; i < L.n_frames(); ++i) slot[L.frames[i]] = i;
  const double level = confident_level(L);
  struct Cam { size_t f; Intrinsics K; Eigen::Isometry3d w2c; Eigen::Vector3d centre; };
  std::vector<Cam> cams;
  for (int64_t fr : first) {
    auto it = slot.find(fr);
    if (it == slot.end()) continue;
    Cam c;
    c.f = it->second;
    if (!fit_intrinsics(L, c.f, level, &c.K)) continue;
    c.w2c = L.poses[c.f].inverse();
    c.centre = L.poses[c.f].translation();
    cams.push_back(c);
  }
  const size_t W = size_t(L.width), H = size_t(L.height), hw = L.pixels();
  size_t visible = 0, agree = 0;
  for (int64_t fr : second) {
    auto it = slot.find(fr);
    if (it == slot.end()) continue;
    size_t f = it->second;
    for (size_t p = 0; p < hw; ++p) {
      if (sigmoid(L.conf_logits[f * hw + p]) < level) continue;
      const float* x = &L.points[(f * hw + p) * 3];
      Eigen::Vector3d X = L.poses[f] * Eigen::Vector3d(x[0], x[1], x[2]);
      if (!X.allFinite()) continue;
      // The first-window camera nearest to this point's own camera sees it most alike.
      const Cam* best = nullptr;
      double bd = INFINITY;
      for (const auto& c : cams) {
        double d = (c.centre - L.poses[f].translation()).squaredNorm();
        if (d < bd) { bd = d; best = &c; }
      }
      if (!best) return -1;
      Eigen::Vector3d l = best->w2c * X;
      if (!(l.z() > 0)) continue;
      // Bilinear depth of the first-window camera's own map at the projection; pixels where the
      // four neighbours disagree (depth edges) or are unconfident are ambiguous and skipped.
      double u = best->K.fx * l.x() / l.z() + best->K.cx - 0.5, v = best->K.fy * l.y() / l.z() + best->K.cy - 0.5;
      if (u < 0 || v < 0 || u >= double(W - 1) || v >= double(H - 1)) continue;
      size_t u0 = size_t(u), v0 = size_t(v);
      double fu = u - double(u0), fv = v - double(v0), z4[4], zmin = INFINITY, zmax = 0;
      bool ok = true;
      for (int k = 0; k < 4 && ok; ++k) {
        size_t q = (v0 + size_t(k / 2)) * W + u0 + size_t(k % 2);
        const float* y = &L.points[(best->f * hw + q) * 3];
        ok = sigmoid(L.conf_logits[best->f * hw + q]) >= level && y[2] > 0;
        z4[k] = y[2];
        zmin = std::min(zmin, z4[k]);
        zmax = std::max(zmax, z4[k]);
      }
      if (!ok || zmax > 1.3 * zmin) continue;
      double za = (z4[0] * (1 - fu) + z4[1] * fu) * (1 - fv) + (z4[2] * (1 - fu) + z4[3] * fu) * fv;
      ++visible;
      if (std::abs(l.z() - za) <= 0.1 * za) ++agree;
    }
  }
  if (visible < size_t(std::max(1, min_pixels))) return -1;
  return double(agree) / double(visible);
}

LoopMeasurement measure_loop(const ChunkData& a, const ChunkData& b, const ChunkData& loop,
                             const std::vector<int64_t>& wa, const std::vector<int64_t>& wb,
                             const AlignOptions& align, const LoopVerifyOptions& opt) {
  LoopMeasurement m;
  m.a = robust_sim3(overlap_correspondences(a, loop, wa, align), align,
                    "loop chunk " + std::to_string(loop.id) + " onto chunk " + std::to_string(a.id));
  m.b = robust_sim3(overlap_correspondences(b, loop, wb, align), align,
                    "loop chunk " + std::to_string(loop.id) + " onto chunk " + std::to_string(b.id));
  m.Z = m.b.S * m.a.S.inverse();  // chunk a -> loop chunk -> chunk b
  m.cross = cross_end_consistency(loop, wa, wb, opt.min_cross_pixels);
  return m;
}

}  // namespace ffvo::postopt
