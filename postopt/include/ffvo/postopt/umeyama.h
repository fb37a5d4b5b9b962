// Weighted least-squares similarity between two point sets (Umeyama 1991), with the true
// weighted least-squares scale  s = trace(D S) / sigma_p^2  - not VGGT-Long's ratio of RMS radii,
// which is biased upward by noise in the target (see docs/long_horizon.md).
//
// Finds (s, R, t) minimising  sum_i w_i |q_i - (s R p_i + t)|^2 . With uniform weights and
// double precision this is exactly evo's geometry.umeyama_alignment (same reflection fix).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "ffvo/postopt/sim3.h"

namespace ffvo::postopt {

struct WeightedMoments;  // defined below

// Accumulated first and second moments of weighted correspondences; adding points is O(1)
// each, so callers can stream millions of pixels without storing them.
struct WeightedMoments {
  double w = 0;
  Eigen::Vector3d sp = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sqp = Eigen::Matrix3d::Zero();  // sum w q p^T
  double spp = 0;                                  // sum w |p|^2
  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& q, double weight) {
    w += weight;
    sp += weight * p;
    sq += weight * q;
    sqp += weight * q * p.transpose();
    spp += weight * p.squaredNorm();
  }
  void merge(const WeightedMoments& o) {
    w += o.w;
    sp += o.sp;
    sq += o.sq;
    sqp += o.sqp;
    spp += o.spp;
  }
};

// Throws ffvo::Error when the total weight is not positive or the points are degenerate
// (all on one point: zero source variance).
Sim3 umeyama_from_moments(const WeightedMoments& m, bool with_scale);

// p: source points, q: target points (same count), w: weights (empty = uniform).
Sim3 umeyama(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q,
             const std::vector<double>& w, bool with_scale);

}  // namespace ffvo::postopt
