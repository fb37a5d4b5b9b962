// f32 C++ model against the float64 PyTorch reference, stage by stage (tests/data/golden).
#include <unistd.h>

#include <cstdio>

#include "model_test_util.h"
#include "ffvo/runtime/cpu.h"

namespace ffvo::model {
namespace {

using namespace testing_util;

constexpr double kTol = 1e-4;  // max relative error at every stage

void expect_stages_match(const quant::SafetensorsFile& ref, const StageCapture& got,
                         const std::vector<std::string>& skip) {
  int compared = 0;
  double worst = 0;
  std::string worst_name;
  for (const auto& t : ref.tensors()) {
    bool skipped = false;
    for (const auto& s : skip) skipped |= t.name == s;
    if (skipped) continue;
    auto it = got.data.find(t.name);
    ASSERT_NE(it, got.data.end()) << "the model emitted no stage " << t.name;
    std::vector<float> r = ref.read_f32(t.name);
    ASSERT_EQ(it->second.size(), r.size()) << t.name;
    double e = max_rel_error(it->second, r);
    EXPECT_LE(e, kTol) << "stage " << t.name << " at isa " << isa_name(active_isa());
    if (e > worst) { worst = e; worst_name = t.name; }
    ++compared;
  }
  std::printf("[isa %s] %d stages, worst max-rel error %.3g (%s)\n", isa_name(active_isa()),
              compared, worst, worst_name.c_str());
  EXPECT_GT(compared, 10);
}

TEST(ModelGolden, F32MatchesReferenceAtEveryStage) {
  Model net(tiny_blob(Precision::F32));
  EXPECT_TRUE(net.has_pose_decoder());
  EXPECT_TRUE(net.has_pi3_camera());
  int t, h, w;
  std::vector<float> imgs = frames_chw(&t, &h, &w);
  StageCapture cap;
  StageHook hook = cap.hook();
  RunOptions ro;
  ro.hook = &hook;
  ro.world_from_pi3 = true;  // the reference's "points" use pi3's poses
  ChunkOutput out = net.run(imgs.data(), t, h, w, ro);

  quant::SafetensorsFile ref(golden("tiny_stages.safetensors"));
  // pd.aux: the aux head is not run at inference; points: checked from the output below.
  expect_stages_match(ref, cap, {"pd.aux", "points"});
  EXPECT_LE(max_rel_error(out.world_points, ref.read_f32("points")), kTol);
  EXPECT_LE(max_rel_error(out.local_points, ref.read_f32("local_points")), kTol);
  EXPECT_LE(max_rel_error(out.conf, ref.read_f32("conf")), kTol);
  std::vector<float> poses;
  for (const auto& p : out.poses) poses.insert(poses.end(), p.begin(), p.end());
  EXPECT_LE(max_rel_error(poses, ref.read_f32("pd.poses")), kTol);
  std::vector<float> pi3;
  for (const auto& p : out.pi3_poses) pi3.insert(pi3.end(), p.begin(), p.end());
  EXPECT_LE(max_rel_error(pi3, ref.read_f32("camera_poses")), kTol);
  EXPECT_EQ(out.camera_tokens.size(), size_t(t) * out.camera_token_dim);
  EXPECT_LE(max_rel_error(out.camera_tokens, ref.read_f32("pd.cbar")), kTol);
}

TEST(ModelGolden, PackedBlobGivesTheSameResult) {
  int t, h, w;
  std::vector<float> imgs = frames_chw(&t, &h, &w);
  Model a(tiny_blob(Precision::F32, false));
  Model b(tiny_blob(Precision::F32, true));
  EXPECT_GT(b.weights().summary().packed_views, 0u);
  EXPECT_EQ(b.weights().summary().packed_at_load, 0u);
  ChunkOutput oa = a.run(imgs.data(), t, h, w), ob = b.run(imgs.data(), t, h, w);
  EXPECT_EQ(oa.local_points, ob.local_points);
  EXPECT_EQ(oa.poses, ob.poses);
}

TEST(ModelGolden, PoseDecoderWindowClipsAtTheChunkEnds) {
  Model net(tiny_blob(Precision::F32));
  quant::SafetensorsFile ref(golden("tiny_window_stages.safetensors"));
  const auto& ft = ref.get("input.features");
  std::vector<float> feat = ref.read_f32("input.features");
  int t = int(ft.shape[0]);
  StageCapture cap;
  StageHook hook = cap.hook();
  RunOptions ro;
  ro.hook = &hook;
  // 3 x 8 patches (h x w) as in the main golden.
  std::vector<Pose> poses = net.run_pose_decoder(feat.data(), t, 3, 8, ro);
  ASSERT_EQ(poses.size(), size_t(t));
  expect_stages_match(ref, cap, {"pd.aux", "input.features"});
}

TEST(ModelGolden, RepeatedRunsAreIdenticalAndAllocateNoMoreArena) {
  Model net(tiny_blob(Precision::F32));
  int t, h, w;
  std::vector<float> imgs = frames_chw(&t, &h, &w);
  ChunkOutput a = net.run(imgs.data(), t, h, w);
  size_t hw = net.arena_high_water();
  ChunkOutput b = net.run(imgs.data(), t, h, w);
  EXPECT_EQ(a.local_points, b.local_points);
  EXPECT_EQ(a.conf, b.conf);
  EXPECT_EQ(net.arena_high_water(), hw);
}

// Frames one per thread (encoder, heads, frame-attention blocks) must give the op-parallel and
// the single-thread results bit for bit, also when the frame count leaves a remainder that runs
// op-parallel (t - 1 frames on 2 threads when t is even, and the reverse).
TEST(ModelGolden, FrameParallelRunsAreBitwiseEqualToSerialOnes) {
  int t, h, w;
  std::vector<float> imgs = frames_chw(&t, &h, &w);
  ASSERT_GE(t, 3);
  for (Precision p : {Precision::F32, Precision::Int8}) {
    ModelOptions par, op, serial;
    par.threads = op.threads = 2;
    op.frame_parallel = false;
    serial.threads = 1;
    Model a(tiny_blob(p), par), b(tiny_blob(p), op), c(tiny_blob(p), serial);
    for (int frames : {t, t - 1}) {
      ChunkOutput oa = a.run(imgs.data(), frames, h, w), ob = b.run(imgs.data(), frames, h, w),
                  oc = c.run(imgs.data(), frames, h, w);
      for (const ChunkOutput* o : {&ob, &oc}) {
        EXPECT_EQ(oa.local_points, o->local_points) << precision_name(p) << " T " << frames;
        EXPECT_EQ(oa.conf, o->conf);
        EXPECT_EQ(oa.poses, o->poses);
        EXPECT_EQ(oa.pi3_poses, o->pi3_poses);
        EXPECT_EQ(oa.pooled_features, o->pooled_features);
        EXPECT_EQ(oa.camera_tokens, o->camera_tokens);
      }
    }
  }
}

TEST(ModelGolden, FrameOrderPermutesPi3Outputs) {
  // pi3 is permutation-equivariant (spec/pi3.md 6): swapping two frames swaps their points.
  Model net(tiny_blob(Precision::F32));
  int t, h, w;
  std::vector<float> imgs = frames_chw(&t, &h, &w);
  ChunkOutput a = net.run(imgs.data(), t, h, w);
  const size_t img = size_t(3 * h * w);
  std::vector<float> swapped(imgs);
  std::copy(imgs.begin(), imgs.begin() + img, swapped.begin() + img);
  std::copy(imgs.begin() + img, imgs.begin() + 2 * img, swapped.begin());
  ChunkOutput b = net.run(swapped.data(), t, h, w);
  const size_t pts = size_t(h * w * 3);
  std::vector<float> a0(a.local_points.begin(), a.local_points.begin() + pts);
  std::vector<float> b1(b.local_points.begin() + pts, b.local_points.begin() + 2 * pts);
  EXPECT_LE(max_rel_error(b1, a0), 1e-5);
}

}  // namespace
}  // namespace ffvo::model
