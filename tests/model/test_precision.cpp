// bf16 / f16 / int8 blobs end to end against the f32 blob of the same checkpoint.
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "model_test_util.h"
#include "ffvo/runtime/cpu.h"

namespace ffvo::model {
namespace {

using namespace testing_util;

double correlation(const std::vector<float>& a, const std::vector<float>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) { ma += a[i]; mb += b[i]; }
  ma /= double(a.size());
  mb /= double(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    double x = a[i] - ma, y = b[i] - mb;
    sab += x * y; saa += x * x; sbb += y * y;
  }
  return sab / std::sqrt(saa * sbb);
}

double rotation_error_deg(const Pose& a, const Pose& b) {
  // angle of Ra^T Rb
  double tr = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) tr += double(a[4 * k + i]) * b[4 * k + i];
  double c = std::max(-1.0, std::min(1.0, (tr - 1) / 2));
  return std::acos(c) * 180.0 / M_PI;
}

double trajectory_extent(const std::vector<Pose>& p) {
  double e = 0;
  for (const auto& a : p)
    for (const auto& b : p) {
      double d = 0;
      for (int i = 0; i < 3; ++i) d += (a[4 * i + 3] - b[4 * i + 3]) * (a[4 * i + 3] - b[4 * i + 3]);
      e = std::max(e, std::sqrt(d));
    }
  return e;
}

double max_translation_error(const std::vector<Pose>& a, const std::vector<Pose>& b) {
  double e = 0;
  for (size_t f = 0; f < a.size(); ++f) {
    double d = 0;
    for (int i = 0; i < 3; ++i) d += (a[f][4 * i + 3] - b[f][4 * i + 3]) * (a[f][4 * i + 3] - b[f][4 * i + 3]);
    e = std::max(e, std::sqrt(d));
  }
  return e;
}

class PrecisionTest : public ::testing::TestWithParam<Precision> {};

TEST_P(PrecisionTest, EndToEndCloseToF32) {
  int t, h, w;
  std::vector<float> imgs = frames_chw(&t, &h, &w);
  Model ref(tiny_blob(Precision::F32));
  Model low(tiny_blob(GetParam()));
  ChunkOutput a = ref.run(imgs.data(), t, h, w), b = low.run(imgs.data(), t, h, w);
  double corr = correlation(a.local_points, b.local_points);
  double corr_w = correlation(a.world_points, b.world_points);
  double rot = 0, rot_pi3 = 0;
  for (int f = 0; f < t; ++f) {
    rot = std::max(rot, rotation_error_deg(a.poses[f], b.poses[f]));
    rot_pi3 = std::max(rot_pi3, rotation_error_deg(a.pi3_poses[f], b.pi3_poses[f]));
  }
  // Translation against the trajectory extent; the tiny random model's cameras barely move,
  // so the extent is floored at the mean camera distance from the origin (a scene-scale).
  double extent = trajectory_extent(a.poses), scale = 0;
  for (const auto& p : a.poses)
    scale += std::sqrt(p[3] * p[3] + p[7] * p[7] + p[11] * p[11]) / double(t);
  double terr = max_translation_error(a.poses, b.poses);
  std::printf("[%s isa %s] local corr %.6f world corr %.6f rot %.4f deg (pi3 head %.4f) "
              "t err %.3g, extent %.3g, scale %.3g\n",
              precision_name(GetParam()), isa_name(active_isa()), corr, corr_w, rot, rot_pi3,
              terr, extent, scale);
  EXPECT_GE(corr, 0.999);
  EXPECT_GE(corr_w, 0.999);
  EXPECT_LE(rot, 0.5);
  EXPECT_LE(rot_pi3, 0.5);
  EXPECT_LE(terr, 0.01 * std::max(extent, scale));
}

INSTANTIATE_TEST_SUITE_P(Modes, PrecisionTest,
                         ::testing::Values(Precision::BF16, Precision::F16, Precision::Int8),
                         [](const ::testing::TestParamInfo<Precision>& i) {
                           return std::string(precision_name(i.param));
                         });

}  // namespace
}  // namespace ffvo::model
