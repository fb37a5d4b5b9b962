// Chunk-to-chunk Sim(3): correspondences from shared frames, then Huber IRLS around the
// weighted Umeyama closed form.
#include "ffvo/postopt/chunk_align.h"

#include "chunk_geometry.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "ffvo/postopt/umeyama.h"
#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace

Correspondences overlap_correspondences(const ChunkData& target, const ChunkData& source,
                                        const std::vector<int64_t>& frames, const AlignOptions& opt) {
  Correspondences c;
  if (target.points.empty() || source.points.empty() || target.conf_logits.empty() || source.conf_logits.empty())
    throw Error("chunk alignment needs point maps and confidences of both chunks (" +
                std::string(chunk_kind_name(target.kind)) + " " + std::to_string(target.id) + ", " +
                chunk_kind_name(source.kind) + " " + std::to_string(source.id) + ")");
  if (target.height != source.height || target.width != source.width)
    throw Error("chunk alignment: point-map sizes differ between chunk " + std::to_string(target.id) +
                " and chunk " + std::to_string(source.id));
  std::map<int64_t, size_t> tslot, sslot;
  for (size_t i = 0; i < target.n_frames(); ++i) tslot[target.frames[i]] = i;
  for (size_t i = 0; i < source.n_frames(); ++i) sslot[source.frames[i]] = i;
  const size_t hw = target.pixels();
  const size_t stride = size_t(std::max(1, opt.pixel_stride));
  // Confidence threshold: factor x the smaller of the two chunks' median weights over the
  // shared frames (VGGT-Long's rule, on sigmoid weights).
  std::vector<std::pair<size_t, size_t>> pairs;
  for (int64_t f : frames) {
    auto a = tslot.find(f), b = sslot.find(f);
    if (a != tslot.end() && b != sslot.end()) pairs.emplace_back(a->second, b->second);
  }
  std::vector<double> wt, ws;
  for (auto [ti, si] : pairs)
    for (size_t p = 0; p < hw; p += stride) {
      double lt = target.conf_logits[ti * hw + p], ls = source.conf_logits[si * hw + p];
      if (std::isfinite(lt)) wt.push_back(sigmoid(lt));
      if (std::isfinite(ls)) ws.push_back(sigmoid(ls));
    }
  const double thr = opt.conf_factor * std::min(median_of(wt), median_of(ws));
  for (auto [ti, si] : pairs) {
    const Eigen::Isometry3d& Tt = target.poses[ti];
    const Eigen::Isometry3d& Ts = source.poses[si];
    for (size_t p = 0; p < hw; p += stride) {
      double ct = sigmoid(target.conf_logits[ti * hw + p]), cs = sigmoid(source.conf_logits[si * hw + p]);
      if (!(ct > thr) || !(cs > thr)) continue;
      const float* xt = &target.points[(ti * hw + p) * 3];
      const float* xs = &source.points[(si * hw + p) * 3];
      Eigen::Vector3d lt(xt[0], xt[1], xt[2]), ls(xs[0], xs[1], xs[2]);
      if (!lt.allFinite() || !ls.allFinite()) continue;
      double depth = lt.norm();
      if (!(depth > 0)) continue;
      c.dst.push_back(Tt * lt);
      c.src.push_back(Ts * ls);
      c.w0.push_back(std::sqrt(ct * cs));
      c.depth.push_back(depth);
    }
  }
  return c;
}

Correspondences overlap_correspondences(const ChunkData& target, const ChunkData& source, const AlignOptions& opt) {
  return overlap_correspondences(target, source, target.frames, opt);
}

AlignResult robust_sim3(const Correspondences& c, const AlignOptions& opt, const std::string& what) {
  const size_t n = c.src.size();
  if (n < size_t(std::max(3, opt.min_points)))
    throw Error(what + ": only " + std::to_string(n) + " usable correspondences (need " +
                std::to_string(std::max(3, opt.min_points)) + ")");
  AlignResult r;
  r.n_points = n;
  r.length_scale = median_of(c.depth);
  // Relative residuals: weights 1/depth^2 turn |q - S p|^2 into (|q - S p| / depth)^2.
  std::vector<double> base(n), w(n), rel(n);
  for (size_t i = 0; i < n; ++i) base[i] = c.w0[i] / (c.depth[i] * c.depth[i]);
  auto solve = [&](const std::vector<double>& wi) {
    WeightedMoments m;
    // Centre on the first target point so that the one-pass moments lose no precision far from
    // the origin of the chunk gauge.
    Eigen::Vector3d o = c.dst[0];
    Eigen::Vector3d op = c.src[0];
    for (size_t i = 0; i < n; ++i) m.add(c.src[i] - op, c.dst[i] - o, wi[i]);
    Sim3 S = umeyama_from_moments(m, opt.with_scale);
    S.t = S.t + o - S.s * (S.R * op);  // undo the centring: q = sR(p - op) + t' + o
    return S;
  };
  Sim3 S = solve(base);
  const double delta = opt.huber_rel;
  for (int it = 0; it < opt.max_iters; ++it) {
    for (size_t i = 0; i < n; ++i) {
      rel[i] = (c.dst[i] - S * c.src[i]).norm() / c.depth[i];
      double h = rel[i] <= delta ? 1.0 : delta / rel[i];
      w[i] = base[i] * h;
    }
    Sim3 next = solve(w);
    r.iterations = it + 1;
    // Relative change: scale, rotation angle, translation over the chunk's length scale.
    double dchange = std::abs(std::log(next.s / S.s)) + rotation_angle(next.R * S.R.transpose()) +
                     (next.t - S.t).norm() / std::max(r.length_scale, 1e-12);
    S = next;
    if (dchange < opt.tol) break;
  }
  double sw = 0, swr = 0;
  size_t inl = 0;
  for (size_t i = 0; i < n; ++i) {
    rel[i] = (c.dst[i] - S * c.src[i]).norm() / c.depth[i];
    if (rel[i] <= delta) {
      ++inl;
      sw += base[i];
      swr += base[i] * rel[i] * rel[i];
    }
  }
  r.S = S;
  r.inlier_fraction = double(inl) / double(n);
  r.rel_rmse = sw > 0 ? std::sqrt(swr / sw) : INFINITY;
  r.rel_median = median_of(rel);
  if (!S.all_finite() || !(S.s > 0)) throw Error(what + ": alignment diverged (non-finite Sim(3))");
  return r;
}

AlignResult align_chunks(const ChunkData& target, const ChunkData& source, const AlignOptions& opt) {
  return robust_sim3(overlap_correspondences(target, source, opt), opt,
                     "aligning chunk " + std::to_string(source.id) + " to chunk " + std::to_string(target.id));
}

}  // namespace ffvo::postopt
