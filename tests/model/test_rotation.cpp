// 3x3 SVD, SO(3) projection (pi3) and Gram-Schmidt (FFVO).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ffvo/model/rotation.h"

namespace ffvo::model {
namespace {

double det(const Mat3& a) {
  return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
         a[2] * (a[3] * a[7] - a[4] * a[6]);
}

void expect_rotation(const Mat3& r) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += r[3 * k + i] * r[3 * k + j];
      EXPECT_NEAR(d, i == j ? 1.0 : 0.0, 1e-12);
    }
  EXPECT_NEAR(det(r), 1.0, 1e-12);
}

TEST(Rotation, SvdReconstructsRandomMatrices) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n;
  for (int trial = 0; trial < 200; ++trial) {
    Mat3 m;
    for (auto& x : m) x = n(rng);
    if (trial % 10 == 0) for (int j = 0; j < 3; ++j) m[6 + j] = m[j] * 2;  // rank 2
    Mat3 u, v;
    std::array<double, 3> s;
    svd3(m, &u, &s, &v);
    EXPECT_GE(s[0], s[1]);
    EXPECT_GE(s[1], s[2]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double r = 0;
        for (int k = 0; k < 3; ++k) r += u[3 * i + k] * s[k] * v[3 * j + k];
        EXPECT_NEAR(r, m[3 * i + j], 1e-12);
      }
  }
}

TEST(Rotation, Rot9ProjectsToTheClosestRotation) {
  // A rotation with noise projects back near it; a reflection-like input still gives det +1.
  const float r9[9] = {0.36f, 0.48f, -0.8f, -0.8f, 0.6f, 0.0f, 0.48f, 0.64f, 0.6f};
  Mat3 r = rot9_to_so3(r9);
  expect_rotation(r);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(r[i], r9[i], 1e-6);
  const float refl[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
  expect_rotation(rot9_to_so3(refl));
  std::mt19937 rng(5);
  std::normal_distribution<float> n;
  for (int t = 0; t < 100; ++t) {
    float m[9];
    for (auto& x : m) x = n(rng);
    expect_rotation(rot9_to_so3(m));
  }
}

TEST(Rotation, GramSchmidtKeepsTheFirstColumnDirection) {
  const float r6[6] = {2, 0, 0, 1, 3, 0};
  Mat3 r = rot6_to_so3(r6);
  expect_rotation(r);
  EXPECT_NEAR(r[0], 1, 1e-12);
  EXPECT_NEAR(r[4], 1, 1e-12);
  EXPECT_NEAR(r[8], 1, 1e-12);
  Pose p = make_pose(r, r6);
  float local[3] = {1, 2, 3}, world[3];
  transform_points(p, local, world, 1);
  EXPECT_FLOAT_EQ(world[0], 3);
  EXPECT_FLOAT_EQ(world[1], 2);
  EXPECT_FLOAT_EQ(world[2], 3);
}

}  // namespace
}  // namespace ffvo::model
