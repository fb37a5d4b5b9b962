// The shipped small model (models/ffvo_small_{f32,int8}.ffvo, trained by this project, see
// docs/model_card.md) on a held-out synthetic clip: the int8 blob must stay within issue 3's
// bounds of the f32 blob (point-map correlation >= 0.999, pose rotation <= 0.5 deg, translation
// <= 1% of the trajectory extent). Accuracy against ground truth is the ablation's business
// (tools/eval_ablation.py, docs/ablation.md).
// The random-weight tiny model cannot be held to these bounds (tests/model/test_precision.cpp
// explains why); a trained one can.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "../common/output_compare.h"
#include "ffvo/model/image_io.h"
#include "ffvo/model/model.h"
#include "ffvo/model/preprocess.h"
#include "ffvo/synth/sequence.h"
#include "ffvo/viewer/offscreen_context.h"

namespace fs = std::filesystem;
using namespace ffvo;

namespace {

constexpr int kFrames = 16, kWidth = 224, kHeight = 70;

std::string shipped(const char* name) { return std::string(FFVO_SOURCE_DIR) + "/models/" + name; }

// A held-out clip (test split: layouts and textures never seen in training) as (T, 3, H, W).
const std::vector<float>& clip() {
  static std::vector<float> chw = [] {
    std::string dir = fs::temp_directory_path().string() + "/ffvo_shipped_model_" + std::to_string(::getpid());
    synth::SequenceOptions o;
    o.out = dir;
    o.seed = 101;
    o.split = synth::Split::kTest;
    o.frames = kFrames;
    o.width = kWidth;
    o.height = kHeight;
    gl::OffscreenContext ctx;
    synth::generate_sequence(ctx, o);
    std::vector<float> v;
    for (int i = 0; i < kFrames; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/image_2/%06d.png", i);
      model::to_chw_float(model::read_image(dir + name), &v);
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
    return v;
  }();
  return chw;
}

using test_compare::correlation;
using test_compare::rotation_error_deg;

double distance(const model::Pose& a, const model::Pose& b) {
  double d = 0;
  for (int i = 0; i < 3; ++i) d += (a[4 * i + 3] - b[4 * i + 3]) * (a[4 * i + 3] - b[4 * i + 3]);
  return std::sqrt(d);
}

double extent(const std::vector<model::Pose>& p) {
  double e = 0;
  for (const auto& a : p)
    for (const auto& b : p) e = std::max(e, distance(a, b));
  return e;
}

}  // namespace

TEST(ShippedModel, Int8StaysWithinTheBoundsOfF32) {
  model::Model f32(shipped("ffvo_small_f32.ffvo")), q8(shipped("ffvo_small_int8.ffvo"));
  ASSERT_TRUE(f32.has_pose_decoder());
  ASSERT_TRUE(f32.has_pi3_camera());
  const auto& x = clip();
  model::ChunkOutput a = f32.run(x.data(), kFrames, kHeight, kWidth);
  model::ChunkOutput b = q8.run(x.data(), kFrames, kHeight, kWidth);

  double corr = correlation(a.local_points, b.local_points);
  double corr_w = correlation(a.world_points, b.world_points);
  double rot = 0, rot_pi3 = 0, terr = 0, terr_pi3 = 0;
  for (int f = 0; f < kFrames; ++f) {
    rot = std::max(rot, rotation_error_deg(a.poses[f], b.poses[f]));
    rot_pi3 = std::max(rot_pi3, rotation_error_deg(a.pi3_poses[f], b.pi3_poses[f]));
    terr = std::max(terr, distance(a.poses[f], b.poses[f]));
    terr_pi3 = std::max(terr_pi3, distance(a.pi3_poses[f], b.pi3_poses[f]));
  }
  double ext = extent(a.poses), ext_pi3 = extent(a.pi3_poses);
  std::printf("int8 vs f32: local corr %.6f world corr %.6f | FFVO rot %.4f deg, t %.4g of extent "
              "%.4g | pi3 head rot %.4f deg, t %.4g of extent %.4g\n",
              corr, corr_w, rot, terr, ext, rot_pi3, terr_pi3, ext_pi3);
  // The clip moves: a model that returned identity poses would pass the bounds below vacuously.
  ASSERT_GT(ext, 0.05);
  EXPECT_GE(corr, 0.999);
  EXPECT_GE(corr_w, 0.999);
  EXPECT_LE(rot, 0.5);
  EXPECT_LE(terr, 0.01 * ext);
  EXPECT_LE(rot_pi3, 0.5);
  EXPECT_LE(terr_pi3, 0.01 * ext_pi3);
}
