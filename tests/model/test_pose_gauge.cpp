// The FFVO translations are brought into the points' unit (model/pose_gauge.h): on a synthetic
// chunk whose points are in a known unit, the scene-unit scale beta is recovered, confidence
// masks the sky, and degenerate chunks return 0 instead of a wrong scale.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ffvo/model/pose_gauge.h"

using namespace ffvo::model;

namespace {

// T cameras moving along z by `step` (scene units), each seeing points at 1..3 scene units
// ahead; the local points are stored divided by `unit` (a backbone with its own arbitrary unit).
// Pixel 0 of every frame is "sky": far away, confidence logit -5.
ChunkOutput make_chunk(int T, double step, double unit, std::vector<Pose>* poses) {
  ChunkOutput o;
  o.frames = T;
  o.height = 4;
  o.width = 5;
  const int pix = o.height * o.width;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5), d(1.0, 3.0);
  poses->clear();
  for (int t = 0; t < T; ++t) {
    Pose p{};
    double yaw = 0.05 * t;
    p[0] = float(std::cos(yaw)), p[2] = float(std::sin(yaw)), p[5] = 1, p[8] = float(-std::sin(yaw)),
    p[10] = float(std::cos(yaw)), p[15] = 1;
    p[3] = 0.3f, p[7] = -0.2f, p[11] = float(step * t);  // camera 0 is not at the origin
    poses->push_back(p);
    for (int k = 0; k < pix; ++k) {
      double z = k == 0 ? 1e3 : d(rng);
      double xyz[3] = {u(rng) * z, u(rng) * z, z};
      for (double v : xyz) o.local_points.push_back(float(v / unit));
      o.conf.push_back(k == 0 ? -5.f : 2.f);
    }
  }
  return o;
}

// The definition beta must satisfy: mean distance of confident scene-unit points from camera 0.
double mean_distance(const std::vector<Pose>& P, const ChunkOutput& o, double beta) {
  const size_t pix = size_t(o.height * o.width);
  double s = 0;
  size_t n = 0;
  for (size_t k = 0; k < P.size() * pix; ++k) {
    if (o.conf[k] < 0) continue;
    const Pose& p = P[k / pix];
    const float* l = &o.local_points[k * 3];
    double w[3];
    for (int r = 0; r < 3; ++r)
      w[r] = beta * (p[r * 4] * l[0] + p[r * 4 + 1] * l[1] + p[r * 4 + 2] * l[2]) + p[r * 4 + 3] - P[0][r * 4 + 3];
    s += std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    ++n;
  }
  return s / double(n);
}

}  // namespace

TEST(PoseGauge, ScaleMakesTheMeanPointDistanceOneAndIgnoresTheSky) {
  for (double unit : {0.01, 1.0, 37.0}) {
    std::vector<Pose> P;
    ChunkOutput o = make_chunk(12, 0.05, unit, &P);
    double beta = ffvo_point_scale(P, o);
    ASSERT_GT(beta, 0);
    // 1e-6, not tighter: the two sides may contract multiply-adds differently (aarch64 FMA).
    EXPECT_NEAR(mean_distance(P, o, beta), 1.0, 1e-6);
    // Points sit at ~2 scene units in a unit `unit` times smaller: beta is about unit / 2 (the
    // sky pixel at 1000 would pull it down 20-fold if it counted).
    EXPECT_GT(beta, 0.2 * unit);
    EXPECT_LT(beta, 1.0 * unit);
    std::vector<Pose> Q = poses_in_point_units(P, beta);
    for (size_t t = 0; t < P.size(); ++t) {
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(Q[t][size_t(r * 4 + 3)], P[t][size_t(r * 4 + 3)] / beta, 1e-5 * (1 + std::abs(Q[t][size_t(r * 4 + 3)])));
        for (int c = 0; c < 3; ++c) EXPECT_EQ(Q[t][size_t(r * 4 + c)], P[t][size_t(r * 4 + c)]);
      }
    }
  }
}

TEST(PoseGauge, DegenerateChunksGiveNoScale) {
  std::vector<Pose> P;
  ChunkOutput o = make_chunk(6, 0.5, 1.0, &P);  // cameras move 2.5 scene units: no scene unit
  EXPECT_EQ(ffvo_point_scale(P, o), 0.0);
  ChunkOutput sky = make_chunk(6, 0.05, 1.0, &P);
  for (float& c : sky.conf) c = -5.f;  // nothing confident
  EXPECT_EQ(ffvo_point_scale(P, sky), 0.0);
  EXPECT_EQ(ffvo_point_scale({}, sky), 0.0);
  std::vector<Pose> same = poses_in_point_units(P, 0.0);  // no scale: poses unchanged
  EXPECT_EQ(same, P);
}
