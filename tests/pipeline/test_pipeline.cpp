// ffvo::Pipeline on the shipped model: the online path (frame count unknown) gives bitwise the
// poses of the offline path, grey and strided views are read as documented, a resumed run
// recomputes nothing and agrees, and bad input is refused with the frame named while every
// committed chunk stays committed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ffvo/pipeline/pipeline.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/runtime/error.h"

namespace {

const std::string kModel = std::string(FFVO_SOURCE_DIR) + "/models/ffvo_small_int8.ffvo";
constexpr int kW = 224, kH = 70;  // the model's native width; 70 = 5 patches

std::string fresh_dir(const std::string& name) {
  std::string d = std::string(FFVO_BINARY_DIR) + "/tests/pipeline_tmp/" + name;
  std::string cmd = "rm -rf '" + d + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return d;
}

// A moving textured scene: frame i is a stripe-and-blob pattern shifted by i pixels.
std::vector<uint8_t> frame_rgb(int i) {
  std::vector<uint8_t> px(size_t(kW) * kH * 3);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const int u = x + 3 * i;
      uint8_t* p = &px[(size_t(y) * kW + size_t(x)) * 3];
      p[0] = uint8_t((u * 7 + y * 3) & 255);
      p[1] = uint8_t(128 + 100 * std::sin(0.05 * u + 0.1 * y));
      p[2] = uint8_t((y * 255) / kH);
    }
  return px;
}

ffvo::FrameView view_of(const std::vector<uint8_t>& px, int channels = 3, size_t stride = 0) {
  ffvo::FrameView v;
  v.data = px.data();
  v.width = kW;
  v.height = kH;
  v.channels = channels;
  v.stride = stride;
  return v;
}

ffvo::PipelineOptions options(const std::string& dir, int64_t expected) {
  ffvo::PipelineOptions o;
  o.model_path = kModel;
  o.threads = 1;
  o.work_dir = dir;
  o.expected_frames = expected;
  o.settings.chunk = 8;
  o.settings.overlap = 4;
  o.postopt.loops = false;
  return o;
}

void expect_same_poses(const ffvo::postopt::Trajectory& a, const ffvo::postopt::Trajectory& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i)
    ASSERT_TRUE(a.poses[i].matrix() == b.poses[i].matrix()) << "frame " << i;
}

}  // namespace

TEST(Pipeline, OnlineGivesTheOfflinePosesBitwiseAndReportsEveryChunk) {
  const int n = 30;  // 7 chunks of 8 sharing 4; the last one [24, 30) comes from finish()
  ffvo::Pipeline off(options(fresh_dir("offline"), n));
  ffvo::Pipeline on(options(fresh_dir("online"), 0));
  std::vector<int64_t> seen;
  on.on_chunk([&](const ffvo::ChunkResult& r) { seen.push_back(r.chunk); });
  for (int i = 0; i < n; ++i) {
    auto px = frame_rgb(i);
    off.push(view_of(px), 0.1 * i);
    on.push(view_of(px), 0.1 * i);
  }
  const auto& a = off.finish();
  const auto& b = on.finish();
  expect_same_poses(a.poses, b.poses);
  ASSERT_EQ(a.chunk_to_world.size(), 7u);
  EXPECT_EQ(seen, (std::vector<int64_t>{0, 1, 2, 3, 4, 5, 6}));
  const auto polled = on.poll();
  ASSERT_EQ(polled.size(), 7u);
  EXPECT_EQ(polled.back().begin, 24);
  EXPECT_EQ(polled.back().end, 30);
  EXPECT_EQ(polled.back().frames.size(), 6u);
  for (const auto& r : polled) EXPECT_GE(r.latency_s, r.network_s);
  EXPECT_EQ(on.store().info().n_frames, n);  // the online store learned the count
  EXPECT_NEAR(b.poses.timestamps[29], 2.9, 1e-12);
  EXPECT_EQ(on.stats().chunks_run, 7);
  EXPECT_EQ(on.stats().network_width, kW);
  EXPECT_EQ(on.stats().network_height, kH);
}

TEST(Pipeline, GreyAndStridedViewsReadAsDocumented) {
  const int n = 8;
  ffvo::Pipeline grey(options(fresh_dir("grey"), n));
  ffvo::Pipeline rgb(options(fresh_dir("rgb_strided"), n));
  for (int i = 0; i < n; ++i) {
    auto px = frame_rgb(i);
    std::vector<uint8_t> g(size_t(kW) * kH), padded(size_t(kW * 3 + 5) * kH, 0xEE);
    for (size_t p = 0; p < g.size(); ++p) g[p] = px[p * 3 + 1];
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        for (int c = 0; c < 3; ++c) padded[size_t(y) * (kW * 3 + 5) + size_t(x) * 3 + size_t(c)] = g[size_t(y) * kW + size_t(x)];
    grey.push(view_of(g, 1), i);
    rgb.push(view_of(padded, 3, kW * 3 + 5), i);
  }
  expect_same_poses(grey.finish().poses, rgb.finish().poses);
}

TEST(Pipeline, ResumeRecomputesNothingAndAgrees) {
  const int n = 20;
  const std::string dir = fresh_dir("resume");
  ffvo::postopt::Trajectory first;
  {
    ffvo::Pipeline p(options(dir, n));
    for (int i = 0; i < n; ++i) p.push(view_of(frame_rgb(i)), i);
    first = p.finish().poses;
  }
  auto o = options(dir, n);
  o.resume = true;
  ffvo::Pipeline p(o);
  for (int i = 0; i < n; ++i) p.push(view_of(frame_rgb(i)), i);
  expect_same_poses(first, p.finish().poses);
  EXPECT_EQ(p.stats().chunks_run, 0);
  EXPECT_EQ(p.stats().chunks_resumed, 4);
}

TEST(Pipeline, BadInputIsRefusedNamingTheFrameAndKeepsCommittedChunks) {
  const std::string dir = fresh_dir("bad");
  ffvo::Pipeline p(options(dir, 0));
  for (int i = 0; i < 12; ++i) p.push(view_of(frame_rgb(i)), i);  // chunks 0 [0,8) and 1 [4,12)
  auto expect_error = [&](const ffvo::FrameView& v, double t, const std::string& name, const std::string& text) {
    try {
      p.push(v, t, name);
      FAIL() << "accepted: " << text;
    } catch (const ffvo::Error& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  auto px = frame_rgb(12);
  expect_error(view_of(px), 11.0, "", "frame 12: timestamp");
  expect_error(view_of(px), std::nan(""), "", "not a finite number");
  ffvo::FrameView small = view_of(px);
  small.width = kW - 2;
  expect_error(small, 12.0, "cam/000012.png", "cam/000012.png: frame is 222x70 but the sequence's first frame is 224x70");
  ffvo::FrameView null = view_of(px);
  null.data = nullptr;
  expect_error(null, 12.0, "", "no pixel data");
  expect_error(view_of(px, 2), 12.0, "", "2 channels");
  expect_error(view_of(px, 3, kW), 12.0, "", "row stride");
  // Nothing above was taken in: the next good frame is still frame 12.
  p.push(view_of(px), 12.0);
  EXPECT_EQ(p.frames_pushed(), 13);
  const auto& r = p.finish();
  EXPECT_EQ(r.poses.size(), 13u);
  expect_error(view_of(px), 13.0, "", "pushed after finish()");
  auto store = ffvo::postopt::ChunkStore::open(dir);
  EXPECT_EQ(store.entries_of(ffvo::postopt::ChunkKind::kSequential).size(), 3u);
}

TEST(Pipeline, StoppingMidDriveKeepsWhatWasCommitted) {
  const std::string dir = fresh_dir("stop");
  {
    ffvo::Pipeline p(options(dir, 0));
    for (int i = 0; i < 16; ++i) p.push(view_of(frame_rgb(i)), i);
    // Destroyed without finish(): the worker stops after the chunk it is running.
  }
  auto store = ffvo::postopt::ChunkStore::open(dir);
  const auto seq = store.entries_of(ffvo::postopt::ChunkKind::kSequential);
  ASSERT_GE(seq.size(), 1u);
  for (size_t k = 0; k < seq.size(); ++k) EXPECT_EQ(seq[k]->id, int64_t(k));  // a prefix, no gaps
  EXPECT_GE(store.info().n_frames, seq.back()->frames.back() + 1);
}

TEST(Pipeline, OptionsAreCheckedBeforeAnyWork) {
  auto o = options(fresh_dir("opts"), 0);
  o.resume = true;
  EXPECT_THROW(ffvo::Pipeline p(o), ffvo::Error);  // resume needs the frame count
  o = options(fresh_dir("opts"), 0);
  o.settings.overlap = 5;  // more than chunk / 2
  try {
    ffvo::Pipeline p(o);
    FAIL();
  } catch (const ffvo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("overlap 5 (option overlap)"), std::string::npos) << e.what();
  }
  o = options(fresh_dir("opts"), 0);
  o.model_path = "/nonexistent/m.ffvo";
  EXPECT_THROW(ffvo::Pipeline p(o), ffvo::Error);
}

TEST(Pipeline, TheMapFusesEveryFrameOnce) {
  // Chunks [0,8), [4,12), ..., [24,30): centres 3.5, 7.5, ..., 23.5, 26.5, so frame 25 lies
  // half-way between the last two; every frame must be fused exactly once.
  const int n = 30;
  ffvo::Pipeline p(options(fresh_dir("fuse"), n));
  for (int i = 0; i < n; ++i) p.push(view_of(frame_rgb(i)), i);
  p.finish();
  EXPECT_EQ(p.fuse_map().frames, size_t(n));
}

TEST(Pipeline, MidDriveLoopPassesReportAndLeaveTheResultAsItWas) {
  const int n = 30;  // chunks 0..6; passes once three chunks are in
  auto o = options(fresh_dir("live_plain"), 0);
  o.postopt.loops = true;
  ffvo::Pipeline plain(o);
  o = options(fresh_dir("live_passes"), 0);
  o.postopt.loops = true;
  o.live_loop_every = 1;
  ffvo::Pipeline live(o);
  std::vector<int64_t> pass_chunks;
  live.on_loop_update([&](const ffvo::LoopUpdate& u) { pass_chunks.push_back(u.chunks); });
  for (int i = 0; i < n; ++i) {
    auto px = frame_rgb(i);
    plain.push(view_of(px), i);
    live.push(view_of(px), i);
    live.drain();  // lockstep: the worker is idle after each window, so every pass is due
  }
  EXPECT_EQ(pass_chunks, (std::vector<int64_t>{3, 4, 5, 6}));
  const auto latest = live.latest_loop_update();
  ASSERT_TRUE(latest);
  EXPECT_EQ(latest->chunks, 6);
  EXPECT_EQ(latest->poses.size(), 28u);  // chunk 5 = [20, 28)
  EXPECT_EQ(latest->poses.timestamps.size(), 28u);
  const auto& a = plain.finish();
  const auto& b = live.finish();
  expect_same_poses(a.poses, b.poses);
  EXPECT_EQ(pass_chunks.size(), 4u);  // none for the tail: finish() closes the loops itself
}
