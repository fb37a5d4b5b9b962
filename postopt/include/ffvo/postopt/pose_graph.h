// Sim(3) pose graph over chunks, solved with Ceres.
//
// Node k: T_k maps chunk-k coordinates to world (chunk 0) coordinates; node 0 is held fixed (the
// gauge), unlike VGGT-Long's free, additive-update LM. Edge (i, j, Z): Z maps chunk-i coordinates
// to chunk-j coordinates, Z ~ T_j^-1 T_i. Residual of E = Z^-1 T_j^-1 T_i (identity when
// consistent), 7 numbers: the displacement E moves chunk i's centre by, / length_i (chunk i's
// extent, so that residuals are dimensionless and independent of where the chunk's gauge put its
// origin), rotation vector, log scale - all divided by the edge's sigma.
// Sequential edges have sigma from their alignment residuals. Loop edges: rounds of a least-squares
// solve from the odometry followed by a Cauchy-loss solve warm-started there; after each round the
// loop with the largest normalised residual above `reject_sigma` is switched off, until none is.
#pragma once
#include <vector>

#include "ffvo/postopt/sim3.h"

namespace ffvo::postopt {

struct PoseGraphEdge {
  int i = 0, j = 0;
  Sim3 Z;
  double sigma = 0.01;     // dimensionless std of each residual component
  double length_i = 1.0;   // chunk i's extent, chunk-i units
  Eigen::Vector3d centre_i = Eigen::Vector3d::Zero();  // chunk i's camera centroid, chunk-i units
  bool is_loop = false;
  bool active = true;
};

struct PoseGraphOptions {
  double loop_cauchy = 2.0;     // minimum Cauchy scale, in sigmas (used: max(this, reject_sigma))
  double reject_sigma = 6.0;    // loop edges with |r| above this after a solve are rejected
  int max_rounds = 20;
  int max_iterations = 200;
  int threads = 2;
};

struct PoseGraphReport {
  int rounds = 0;
  std::vector<size_t> rejected;  // indices into the edge list
  std::vector<double> rejected_residual;  // their normalised residual when rejected
  double max_sequential_residual = 0;     // after the final solve
  double initial_cost = 0, final_cost = 0;
  bool converged = false;
};

// Normalised residual norm of one edge for the given nodes.
double edge_residual_norm(const std::vector<Sim3>& nodes, const PoseGraphEdge& e);

// `nodes` holds the initial guess (odometry) and receives the solution. Throws ffvo::Error on
// inconsistent input (edge indices out of range, non-positive sigma or length).
PoseGraphReport optimize_pose_graph(std::vector<Sim3>& nodes, std::vector<PoseGraphEdge>& edges,
                                    const PoseGraphOptions& opt);

}  // namespace ffvo::postopt
