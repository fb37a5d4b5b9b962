// Camera construction: the top-down fit frames everything, the chase view sits behind the
// chosen pose, up is found from driving rotations.
#include <gtest/gtest.h>

#include "ffvo/viewer/camera.h"

using namespace ffvo::viewer;

TEST(Views, TopDownFitKeepsEverythingInsideTheMargins) {
  // A 3.7 km-wide trajectory: every pose must land inside the image, margins kept.
  std::vector<double> pos;
  for (int i = 0; i <= 100; ++i) pos.insert(pos.end(), {i * 37.0, 500.0 * std::sin(i * 0.1), 0.0});
  Scene s;
  TrajectoryView t;
  t.count = 101;
  t.positions = pos.data();
  s.trajectories.push_back(t);
  TopDownSpec spec;
  spec.north = {0, 1, 0};
  const Camera c = top_down_camera(s, spec, 1000, 500);
  EXPECT_TRUE(c.orthographic);
  EXPECT_NEAR(c.metres_per_pixel, 3700.0 / (1000 * 0.92), 1e-6);
  const Mat4 m = c.view_proj();
  for (size_t i = 0; i < t.count; ++i) {
    const auto q = transform(m, {pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]});
    EXPECT_LE(std::abs(q[0] / q[3]), 0.92 + 1e-9);
    EXPECT_LE(std::abs(q[1] / q[3]), 0.92 + 1e-9);
  }
  EXPECT_EQ(count_visible(s, c, 1000), 101u);
}

TEST(Views, ChaseCameraLooksAlongTheCameraHeading) {
  // OpenCV camera looking along world +x, z up: R columns (right, down, forward) = (-y, -z, +x).
  const double rot[9] = {0, 0, 1, -1, 0, 0, 0, -1, 0};
  const double pos[3] = {100, 50, 2};
  Scene s;
  TrajectoryView t;
  t.count = 1;
  t.positions = pos;
  t.rotations = rot;
  s.trajectories.push_back(t);
  s.up = up_from_rotations(t, {0, 0, 0});
  EXPECT_NEAR(s.up.z, 1.0, 1e-12);
  const Camera c = chase_camera(s, ChaseSpec{}, 640, 360);
  // The followed pose is ahead of the camera (negative view z) and on the image's centre line.
  const auto v = transform(c.view, {pos[0], pos[1], pos[2]});
  EXPECT_LT(v[2], 0);
  EXPECT_NEAR(v[0], 0, 1e-9);
  // A point further along the heading is further away.
  const auto w = transform(c.view, {pos[0] + 50, pos[1], pos[2]});
  EXPECT_LT(w[2], v[2]);
}
