// Sim(3) pose graph: a drifting ring closed by a loop, a false loop among true ones rejected,
// bad edges refused.
#include <gtest/gtest.h>

#include <random>

#include "ffvo/postopt/pose_graph.h"
#include "ffvo/runtime/error.h"

using namespace ffvo::postopt;

namespace {

// Nodes on a circle (radius 50), each chunk in its own gauge: T_k maps chunk k -> world.
std::vector<Sim3> ring(int n) {
  std::vector<Sim3> t;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g;
  for (int k = 0; k < n; ++k) {
    double a = 2 * M_PI * k / n;
    Sim3 S;
    S.s = k == 0 ? 1.0 : std::exp(0.5 * g(rng));
    S.R = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
    S.t = Eigen::Vector3d(50 * std::cos(a), 0, 50 * std::sin(a));
    if (k == 0) S.t.setZero(), S.R.setIdentity();
    t.push_back(S);
  }
  return t;
}

PoseGraphEdge edge(const std::vector<Sim3>& truth, int i, int j, const Sim3& bias, bool loop) {
  PoseGraphEdge e;
  e.i = i;
  e.j = j;
  e.Z = (truth[size_t(j)].inverse() * truth[size_t(i)]) * bias;
  e.sigma = 0.01;
  e.length_i = 10.0 / truth[size_t(i)].s;
  e.is_loop = loop;
  return e;
}

double position_error(const std::vector<Sim3>& a, const std::vector<Sim3>& b) {
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += (a[k].t - b[k].t).squaredNorm();
  return std::sqrt(s / double(a.size()));
}

Sim3 drift() {
  Sim3 b;
  b.s = 1.01;
  b.R = Eigen::AngleAxisd(0.004, Eigen::Vector3d::UnitY()).toRotationMatrix();
  b.t = Eigen::Vector3d(0.02, 0, 0);
  return b;
}

std::vector<Sim3> chain(const std::vector<PoseGraphEdge>& edges, size_t n) {
  std::vector<Sim3> nodes{Sim3::identity()};
  for (size_t k = 1; k < n; ++k) nodes.push_back(nodes.back() * edges[k - 1].Z);
  return nodes;
}

}  // namespace

TEST(PoseGraph, LoopRemovesChainDrift) {
  const int n = 30;
  std::vector<Sim3> truth = ring(n);
  std::vector<PoseGraphEdge> edges;
  for (int k = 1; k < n; ++k) edges.push_back(edge(truth, k, k - 1, drift(), false));
  std::vector<Sim3> nodes = chain(edges, n);
  const double before = position_error(nodes, truth);
  edges.push_back(edge(truth, n - 1, 0, Sim3::identity(), true));  // exact loop
  PoseGraphReport rep = optimize_pose_graph(nodes, edges, PoseGraphOptions());
  const double after = position_error(nodes, truth);
  EXPECT_TRUE(rep.rejected.empty());
  EXPECT_GT(before, 5.0);
  EXPECT_LT(after, 0.25 * before) << "before " << before << " after " << after;
  EXPECT_LT((nodes[0].t).norm(), 1e-12);  // the gauge node stays fixed
  EXPECT_LT(edge_residual_norm(nodes, edges.back()), edge_residual_norm(chain(edges, n), edges.back()));
}

TEST(PoseGraph, FalseLoopAmongTrueOnesIsRejected) {
  const int n = 40;
  std::vector<Sim3> truth = ring(n);
  std::vector<PoseGraphEdge> edges;
  for (int k = 1; k < n; ++k) edges.push_back(edge(truth, k, k - 1, drift(), false));
  std::vector<Sim3> nodes = chain(edges, n);
  for (int k = 10; k < n; k += 6) edges.push_back(edge(truth, k, k - 10, Sim3::identity(), true));
  std::vector<PoseGraphEdge> true_only = edges;
  std::vector<Sim3> reference = nodes;
  optimize_pose_graph(reference, true_only, PoseGraphOptions());
  Sim3 wrong;  // claims chunk 25 sits where chunk 5 is, 20 m off
  wrong.t = Eigen::Vector3d(15, 0, 12);
  edges.push_back(edge(truth, 25, 5, wrong, true));
  const size_t false_edge = edges.size() - 1;
  PoseGraphReport rep = optimize_pose_graph(nodes, edges, PoseGraphOptions());
  ASSERT_EQ(rep.rejected.size(), 1u);
  EXPECT_EQ(rep.rejected[0], false_edge);
  EXPECT_FALSE(edges[false_edge].active);
  for (size_t k = 0; k < false_edge; ++k) EXPECT_TRUE(edges[k].active);
  // The result is the one without the false loop (and much better than the drifting chain).
  EXPECT_LT(position_error(nodes, reference), 1e-6);
  EXPECT_LT(position_error(nodes, truth), 0.25 * position_error(chain(edges, n), truth));
}

TEST(PoseGraph, RefusesBadEdges) {
  std::vector<Sim3> nodes(3);
  std::vector<PoseGraphEdge> edges(1);
  edges[0].i = 1;
  edges[0].j = 5;
  EXPECT_THROW(optimize_pose_graph(nodes, edges, PoseGraphOptions()), ffvo::Error);
  edges[0].j = 0;
  edges[0].sigma = 0;
  EXPECT_THROW(optimize_pose_graph(nodes, edges, PoseGraphOptions()), ffvo::Error);
  std::vector<Sim3> none;
  EXPECT_THROW(optimize_pose_graph(none, edges, PoseGraphOptions()), ffvo::Error);
}
