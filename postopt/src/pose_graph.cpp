// Ceres Sim(3) pose graph: per node a unit quaternion (manifold), a translation and a log-scale.
#include "ffvo/postopt/pose_graph.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

struct NodeParams {
  double q[4];  // w x y z (Ceres order)
  double t[3];
  double logs;
};

NodeParams to_params(const Sim3& S) {
  Eigen::Quaterniond q(S.R);
  q.normalize();
  return {{q.w(), q.x(), q.y(), q.z()}, {S.t.x(), S.t.y(), S.t.z()}, std::log(S.s)};
}

Sim3 from_params(const NodeParams& p) {
  Sim3 S;
  S.R = Eigen::Quaterniond(p.q[0], p.q[1], p.q[2], p.q[3]).normalized().toRotationMatrix();
  S.t = Eigen::Vector3d(p.t[0], p.t[1], p.t[2]);
  S.s = std::exp(p.logs);
  return S;
}

// E = Z^-1 (T_j^-1 T_i). With C = T_j^-1 T_i = (s_i/s_j, Rj^T Ri, Rj^T (t_i - t_j) / s_j),
// E = (s_c/s_z, Rz^T Rc, Rz^T (t_c - t_z) / s_z).
struct EdgeCost {
  double zq[4], zt[3], zlogs, inv_len, inv_sigma, c[3];

  template <class T>
  bool operator()(const T* qi, const T* ti, const T* si, const T* qj, const T* tj, const T* sj, T* r) const {
    T qj_inv[4] = {qj[0], -qj[1], -qj[2], -qj[3]};
    T qz_inv[4] = {T(zq[0]), T(-zq[1]), T(-zq[2]), T(-zq[3])};
    T dt[3] = {ti[0] - tj[0], ti[1] - tj[1], ti[2] - tj[2]};
    T tc[3];
    ceres::UnitQuaternionRotatePoint(qj_inv, dt, tc);
    T inv_sj = ceres::exp(-sj[0]);
    for (int k = 0; k < 3; ++k) tc[k] = tc[k] * inv_sj - T(zt[k]);
    T te[3];
    ceres::UnitQuaternionRotatePoint(qz_inv, tc, te);
    T inv_sz = T(std::exp(-zlogs));
    T qc[4], qe[4];
    ceres::QuaternionProduct(qj_inv, qi, qc);
    ceres::QuaternionProduct(qz_inv, qc, qe);
    T aa[3];
    ceres::QuaternionToAngleAxis(qe, aa);
    // Displacement of the chunk centre: E(c) - c = s_e R_e c + t_e - c.
    T cc[3] = {T(c[0]), T(c[1]), T(c[2])}, rc[3];
    ceres::UnitQuaternionRotatePoint(qe, cc, rc);
    T se = ceres::exp(si[0] - sj[0] - T(zlogs));
    for (int k = 0; k < 3; ++k) {
      r[k] = (se * rc[k] + te[k] * inv_sz - cc[k]) * T(inv_len) * T(inv_sigma);
      r[3 + k] = aa[k] * T(inv_sigma);
    }
    r[6] = (si[0] - sj[0] - T(zlogs)) * T(inv_sigma);
    return true;
  }
};

EdgeCost make_cost(const PoseGraphEdge& e) {
  Eigen::Quaterniond q(e.Z.R);
  q.normalize();
  return {{q.w(), q.x(), q.y(), q.z()}, {e.Z.t.x(), e.Z.t.y(), e.Z.t.z()}, std::log(e.Z.s),
          1.0 / e.length_i, 1.0 / e.sigma, {e.centre_i.x(), e.centre_i.y(), e.centre_i.z()}};
}

void check_edges(size_t n_nodes, const std::vector<PoseGraphEdge>& edges) {
  for (size_t k = 0; k < edges.size(); ++k) {
    const auto& e = edges[k];
    if (e.i < 0 || e.j < 0 || size_t(e.i) >= n_nodes || size_t(e.j) >= n_nodes || e.i == e.j)
      throw Error("pose graph: edge " + std::to_string(k) + " joins invalid nodes " + std::to_string(e.i) +
                  " and " + std::to_string(e.j) + " (" + std::to_string(n_nodes) + " nodes)");
    if (!(e.sigma > 0) || !(e.length_i > 0) || !e.Z.all_finite() || !(e.Z.s > 0))
      throw Error("pose graph: edge " + std::to_string(k) + " has a non-positive sigma/length or a bad measurement");
  }
}

double solve_once(std::vector<NodeParams>& p, const std::vector<PoseGraphEdge>& edges,
                  const PoseGraphOptions& opt, double cauchy, double* initial_cost, bool* converged) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::QuaternionManifold qman;  // Ceres order: w, x, y, z
  for (auto& n : p) {
    problem.AddParameterBlock(n.q, 4, &qman);
    problem.AddParameterBlock(n.t, 3);
    problem.AddParameterBlock(&n.logs, 1);
  }
  for (const auto& e : edges) {
    if (!e.active) continue;
    auto* cost = new ceres::AutoDiffCostFunction<EdgeCost, 7, 4, 3, 1, 4, 3, 1>(new EdgeCost(make_cost(e)));
    ceres::LossFunction* loss = (e.is_loop && cauchy > 0) ? new ceres::CauchyLoss(cauchy) : nullptr;
    NodeParams& a = p[size_t(e.i)];
    NodeParams& b = p[size_t(e.j)];
    problem.AddResidualBlock(cost, loss, a.q, a.t, &a.logs, b.q, b.t, &b.logs);
  }
  problem.SetParameterBlockConstant(p[0].q);
  problem.SetParameterBlockConstant(p[0].t);
  problem.SetParameterBlockConstant(&p[0].logs);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = std::max(1, opt.threads);
  so.function_tolerance = 1e-10;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-10;
  ceres::Solver::Summary sum;
  ceres::Solve(so, &problem, &sum);
  if (initial_cost) *initial_cost = sum.initial_cost;
  if (converged) *converged = sum.termination_type == ceres::CONVERGENCE;
  return sum.final_cost;
}

}  // namespace

double edge_residual_norm(const std::vector<Sim3>& nodes, const PoseGraphEdge& e) {
  NodeParams a = to_params(nodes[size_t(e.i)]), b = to_params(nodes[size_t(e.j)]);
  double r[7];
  make_cost(e)(a.q, a.t, &a.logs, b.q, b.t, &b.logs, r);
  double s = 0;
  for (double v : r) s += v * v;
  return std::sqrt(s);
}

PoseGraphReport optimize_pose_graph(std::vector<Sim3>& nodes, std::vector<PoseGraphEdge>& edges,
                                    const PoseGraphOptions& opt) {
  if (nodes.empty()) throw Error("pose graph: no nodes");
  check_edges(nodes.size(), edges);
  PoseGraphReport rep;
  const std::vector<Sim3> init = nodes;
  // Least squares from the odometry pulls every loop in; a Cauchy solve warm-started there then
  // lets the consistent loops agree and leaves an inconsistent one with a large residual. (A
  // robust loss from the odometry itself would give up loops that start 100 sigma away.)
  auto solve = [&](const std::vector<Sim3>& start, double cauchy) {
    std::vector<NodeParams> p;
    for (const auto& n : start) p.push_back(to_params(n));
    double c0 = 0;
    rep.final_cost = solve_once(p, edges, opt, cauchy, &c0, &rep.converged);
    if (rep.rounds == 0) rep.initial_cost = c0;
    ++rep.rounds;
    for (size_t k = 0; k < nodes.size(); ++k) nodes[k] = from_params(p[k]);
  };
  const double cauchy = std::max(opt.loop_cauchy, opt.reject_sigma);
  for (int round = 0; round < opt.max_rounds; ++round) {
    solve(init, 0.0);
    solve(nodes, cauchy);
    double worst = opt.reject_sigma;
    size_t worst_k = edges.size();
    for (size_t k = 0; k < edges.size(); ++k) {
      if (!edges[k].is_loop || !edges[k].active) continue;
      double r = edge_residual_norm(nodes, edges[k]);
      if (r > worst) {
        worst = r;
        worst_k = k;
      }
    }
    if (worst_k == edges.size()) break;
    edges[worst_k].active = false;  // one at a time: the worst may have distorted the others
    rep.rejected.push_back(worst_k);
    rep.rejected_residual.push_back(worst);
  }
  rep.max_sequential_residual = 0;
  for (const auto& e : edges)
    if (!e.is_loop) rep.max_sequential_residual = std::max(rep.max_sequential_residual, edge_residual_norm(nodes, e));
  return rep;
}

}  // namespace ffvo::postopt
