// Weighted Umeyama: centred cross-covariance -> SVD -> rotation with reflection fix ->
// least-squares scale -> translation.
#include "ffvo/postopt/umeyama.h"

#include <Eigen/SVD>
#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

// cov = sum_i w_i (q_i - mq)(p_i - mp)^T / W ; var_p = sum_i w_i |p_i - mp|^2 / W.
Sim3 solve(const Eigen::Matrix3d& cov, double var_p, const Eigen::Vector3d& mp,
           const Eigen::Vector3d& mq, bool with_scale) {
  if (!(var_p > 0) || !cov.allFinite())
    throw Error("Umeyama alignment: degenerate point set (zero spread or non-finite values)");
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  // Rank < 2 leaves the rotation undetermined (points on a line): refuse, as evo does.
  if (d(1) <= 1e-15 * std::max(1.0, d(0)))
    throw Error("Umeyama alignment: degenerate covariance rank (points collinear)");
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  Sim3 out;
  out.R = svd.matrixU() * S * svd.matrixV().transpose();
  out.s = with_scale ? (d.asDiagonal() * S).trace() / var_p : 1.0;
  out.t = mq - out.s * (out.R * mp);
  return out;
}

}  // namespace

Sim3 umeyama_from_moments(const WeightedMoments& m, bool with_scale) {
  if (!(m.w > 0)) throw Error("Umeyama alignment: total weight is zero (no usable points)");
  Eigen::Vector3d mp = m.sp / m.w, mq = m.sq / m.w;
  Eigen::Matrix3d cov = m.sqp / m.w - mq * mp.transpose();
  double var_p = m.spp / m.w - mp.squaredNorm();
  return solve(cov, var_p, mp, mq, with_scale);
}

Sim3 umeyama(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q,
             const std::vector<double>& w, bool with_scale) {
  const size_t n = p.size();
  if (q.size() != n || (!w.empty() && w.size() != n))
    throw Error("Umeyama alignment: " + std::to_string(n) + " source points, " +
                std::to_string(q.size()) + " targets, " + std::to_string(w.size()) + " weights");
  if (n < 3) throw Error("Umeyama alignment needs at least 3 points, got " + std::to_string(n));
  double W = 0;
  Eigen::Vector3d mp = Eigen::Vector3d::Zero(), mq = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    double wi = w.empty() ? 1.0 : w[i];
    if (!(wi >= 0)) throw Error("Umeyama alignment: negative or NaN weight at point " + std::to_string(i));
    W += wi;
    mp += wi * p[i];
    mq += wi * q[i];
  }
  if (!(W > 0)) throw Error("Umeyama alignment: total weight is zero (no usable points)");
  mp /= W;
  mq /= W;
  // Two passes (centre first) so that far-from-origin trajectories lose no precision.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double var_p = 0;
  for (size_t i = 0; i < n; ++i) {
    double wi = w.empty() ? 1.0 : w[i];
    Eigen::Vector3d dp = p[i] - mp, dq = q[i] - mq;
    cov += wi * dq * dp.transpose();
    var_p += wi * dp.squaredNorm();
  }
  return solve(cov / W, var_p / W, mp, mq, with_scale);
}

}  // namespace ffvo::postopt
