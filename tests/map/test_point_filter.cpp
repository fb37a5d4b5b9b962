// pi3's keep rule: sigmoid(conf) > threshold, and no depth/normal edge.
#include <gtest/gtest.h>

#include "ffvo/map/point_filter.h"
#include "ffvo/map/synthetic_scene.h"

using namespace ffvo::map;

namespace {

Pinhole small_camera() { return Pinhole{64, 48, 50, 50, 32, 24}; }

// A wall 10 m ahead with a 2 m deep box in front covering the left half of the image.
Scene step_scene() {
  Scene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 10.0, {{100, 100, 100}}});
  s.boxes.push_back({Eigen::Vector3d(-50, -50, 8.0), Eigen::Vector3d(0.0, 50, 9.0), {{200, 0, 0}}});
  return s;
}

}  // namespace

TEST(PointFilter, SigmoidThreshold) {
  EXPECT_FLOAT_EQ(sigmoid(0.0f), 0.5f);
  Scene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 10.0, {{1, 2, 3}}});
  PointMap m = render_point_map(s, small_camera(), Eigen::Matrix4d::Identity(), 0, 4.0f);
  // logit(0.1) = -2.197; pixels just below and just above it.
  m.conf_logits[0] = -2.25f;
  m.conf_logits[1] = -2.15f;
  const auto keep = keep_mask(m.view(), FilterOptions{});
  EXPECT_EQ(keep[0], 0);
  EXPECT_EQ(keep[1], 1);
  FilterOptions strict;
  strict.conf_threshold = 0.99f;  // sigmoid(4) = 0.982
  const auto none = keep_mask(m.view(), strict);
  for (uint8_t k : none) ASSERT_EQ(k, 0);
}

TEST(PointFilter, FlatWallHasNoEdges) {
  Scene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 10.0, {{1, 2, 3}}});
  PointMap m = render_point_map(s, small_camera(), Eigen::Matrix4d::Identity(), 0);
  const auto edge = depth_normal_edge(m.view(), 0.03f, 5.0f);
  for (uint8_t e : edge) ASSERT_EQ(e, 0);
}

TEST(PointFilter, DepthStepIsAnEdgeOnlyAtTheStep) {
  PointMap m = render_point_map(step_scene(), small_camera(), Eigen::Matrix4d::Identity(), 0);
  const auto edge = depth_normal_edge(m.view(), 0.03f, 5.0f);
  // The box's right face (x = 0) projects to column cx = 32; the box front is columns < 32.
  const int w = 64;
  for (int y = 2; y < 46; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool near_step = x >= 29 && x <= 34;
      if (!near_step) {
        EXPECT_EQ(edge[y * w + x], 0) << x << "," << y;
      }
    }
    int hits = 0;
    for (int x = 29; x <= 34; ++x) hits += edge[y * w + x];
    EXPECT_GE(hits, 1) << "row " << y;
  }
  // The edge pixels are dropped by keep_mask and kept with the edge filter off.
  FilterOptions no_edge;
  no_edge.edge_filter = false;
  const auto keep_all = keep_mask(m.view(), no_edge);
  const auto keep = keep_mask(m.view(), FilterOptions{});
  size_t all = 0, kept = 0, edges = 0;
  for (size_t i = 0; i < keep.size(); ++i) all += keep_all[i], kept += keep[i], edges += edge[i];
  EXPECT_EQ(all, keep.size());
  EXPECT_EQ(kept, all - edges);
}

TEST(PointFilter, NonFiniteAndNegativeDepthAreDropped) {
  Scene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 10.0, {{1, 2, 3}}});
  PointMap m = render_point_map(s, small_camera(), Eigen::Matrix4d::Identity(), 0);
  m.local_points[5 * 3 + 2] = std::numeric_limits<float>::quiet_NaN();
  m.local_points[7 * 3 + 2] = -1.0f;
  FilterOptions no_edge;
  no_edge.edge_filter = false;
  const auto keep = keep_mask(m.view(), no_edge);
  EXPECT_EQ(keep[5], 0);
  EXPECT_EQ(keep[7], 0);
  EXPECT_EQ(keep[6], 1);
}
