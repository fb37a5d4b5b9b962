// Chunk-to-chunk Sim(3) from shared camera poses: chordal rotation mean, then least-squares
// scale and translation of the centres, inside a small Huber IRLS (one bad frame of a dozen
// should not pull the whole chunk).
#include "ffvo/postopt/camera_align.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "chunk_geometry.h"
#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

struct SharedPoses {
  std::vector<Eigen::Isometry3d> dst, src;
};

SharedPoses shared_poses(const ChunkData& target, const ChunkData& source) {
  std::map<int64_t, size_t> sslot;
  for (size_t i = 0; i < source.n_frames(); ++i) sslot[source.frames[i]] = i;
  SharedPoses s;
  for (size_t i = 0; i < target.n_frames(); ++i) {
    auto it = sslot.find(target.frames[i]);
    if (it == sslot.end()) continue;
    s.dst.push_back(target.poses[i]);
    s.src.push_back(source.poses[it->second]);
  }
  return s;
}

// The target's median point distance over the shared frames: residuals then read as "fraction
// of scene depth", as in align_chunks.
double shared_depth(const ChunkData& target, const ChunkData& source) {
  const std::set<int64_t> shared(source.frames.begin(), source.frames.end());
  std::vector<size_t> slots;
  for (size_t f = 0; f < target.n_frames(); ++f)
    if (shared.count(target.frames[f])) slots.push_back(f);
  return median_point_distance(target, slots);
}

Sim3 solve(const SharedPoses& sp, const std::vector<double>& w, bool with_scale) {
  const size_t n = sp.dst.size();
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  double W = 0;
  Eigen::Vector3d md = Eigen::Vector3d::Zero(), ms = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    M += w[i] * sp.dst[i].linear() * sp.src[i].linear().transpose();
    md += w[i] * sp.dst[i].translation();
    ms += w[i] * sp.src[i].translation();
    W += w[i];
  }
  md /= W;
  ms /= W;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  Sim3 S;
  S.R = svd.matrixU() * D * svd.matrixV().transpose();
  double num = 0, den = 0;
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3d a = S.R * (sp.src[i].translation() - ms), b = sp.dst[i].translation() - md;
    num += w[i] * a.dot(b);
    den += w[i] * a.squaredNorm();
  }
  S.s = with_scale ? num / den : 1.0;
  S.t = md - S.s * (S.R * ms);
  return S;
}

}  // namespace

AlignResult align_on_cameras(const ChunkData& target, const ChunkData& source, const AlignOptions& opt,
                             double min_spread) {
  const std::string what =
      "aligning chunk " + std::to_string(source.id) + " to chunk " + std::to_string(target.id) + " on cameras";
  SharedPoses sp = shared_poses(target, source);
  const size_t n = sp.dst.size();
  if (n < 2) throw Error(what + ": " + std::to_string(n) + " shared frames (need 2)");
  AlignResult r;
  r.on_cameras = true;
  r.n_points = n;
  // Spreads of both centre sets about their means: the scale is only as good as the motion.
  const double spread_dst = centre_spread(sp.dst), spread_src = centre_spread(sp.src);
  double L = shared_depth(target, source);
  if (!(L > 0)) L = spread_dst;
  r.length_scale = L;
  if (!(spread_src > min_spread * L) || !(spread_dst > min_spread * L))
    throw Error(what + ": the cameras hardly move over the shared frames (spread " + std::to_string(spread_src) +
                " / " + std::to_string(spread_dst) + " against depth " + std::to_string(L) + ")");
  std::vector<double> w(n, 1.0), rel(n);
  auto residual = [&](const Sim3& S, size_t i) {
    Eigen::Isometry3d moved = S.apply_to_pose(sp.src[i]);
    double dc = (moved.translation() - sp.dst[i].translation()).norm() / L;
    double da = rotation_angle(moved.linear() * sp.dst[i].linear().transpose());
    return std::sqrt(dc * dc + da * da);
  };
  Sim3 S = solve(sp, w, opt.with_scale);
  for (int it = 0; it < opt.max_iters; ++it) {
    for (size_t i = 0; i < n; ++i) {
      rel[i] = residual(S, i);
      w[i] = rel[i] <= opt.huber_rel ? 1.0 : opt.huber_rel / rel[i];
    }
    Sim3 next = solve(sp, w, opt.with_scale);
    r.iterations = it + 1;
    double change = std::abs(std::log(next.s / S.s)) + rotation_angle(next.R * S.R.transpose()) +
                    (next.t - S.t).norm() / L;
    S = next;
    if (change < opt.tol) break;
  }
  size_t inl = 0;
  double sr = 0;
  for (size_t i = 0; i < n; ++i) {
    rel[i] = residual(S, i);
    sr += rel[i] * rel[i];
    if (rel[i] <= opt.huber_rel) ++inl;
  }
  r.S = S;
  r.rel_rmse = std::sqrt(sr / double(n));
  r.inlier_fraction = double(inl) / double(n);
  r.rel_median = median_of(rel);
  if (!S.all_finite() || !(S.s > 0)) throw Error(what + ": alignment diverged (non-finite or non-positive scale)");
  return r;
}

AlignResult align_chunks_auto(const ChunkData& target, const ChunkData& source, const AlignOptions& opt) {
  if (opt.on == AlignOn::kPoints) return align_chunks(target, source, opt);
  try {
    return align_on_cameras(target, source, opt);
  } catch (const Error&) {
    // Standing still over the overlap: the centres carry no scale, the point maps still do.
    return align_chunks(target, source, opt);
  }
}

}  // namespace ffvo::postopt
