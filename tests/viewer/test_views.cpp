// Camera construction: the top-down fit frames everything, the chase view sits behind the
// chosen pose, up is found from driving rotations.
#include <gtest/gtest.h>

#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/framing.h"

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

TEST(Views, FramingIgnoresStrayPointsAndScalesToTheScene) {
  // A 0.1-unit patch of 10000 points (a monocular run's scale) and 5 stray points 1000 units off.
  std::vector<float> xyz;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) xyz.insert(xyz.end(), {i * 0.001f, j * 0.001f, 0.0f});
  for (int k = 0; k < 5; ++k) xyz.insert(xyz.end(), {1000.0f + k, -1000.0f, 50.0f});
  std::vector<double> pos, rot;
  for (int i = 0; i < 20; ++i) {  // driving along +y a 0.005 step, camera forward = +y, z up
    pos.insert(pos.end(), {0.05, i * 0.005, 0.001});
    rot.insert(rot.end(), {1, 0, 0, 0, 0, 1, 0, -1, 0});
  }
  Scene s;
  s.points = {xyz.size() / 3, xyz.data(), nullptr, nullptr, nullptr};
  TrajectoryView t;
  t.count = 20;
  t.positions = pos.data();
  t.rotations = rot.data();
  s.trajectories.push_back(t);
  TopDownSpec spec;
  spec.north = {0, 1, 0};
  const Camera top = top_down_camera(s, spec, 400, 400);
  EXPECT_LT(top.metres_per_pixel, 0.2 / 400);  // fitted to the patch, not to the strays
  const OrbitSpec o = orbit_fit(s);
  EXPECT_LT(o.distance, 0.5);
  EXPECT_NEAR(o.target.x, 0.05, 0.02);
  EXPECT_NEAR(scene_unit(s), 0.05, 1e-9);  // ten median steps
  const Camera chase = chase_camera(s, ChaseSpec{}, 320, 180);
  EXPECT_LT(chase.span, 0.5);  // 1.4 units of 0.05 behind, not 14 "metres"
  EXPECT_GT(auto_point_size(s, top, s.points.count), 0.99f);
}
