// Loop detection on features, the chunk schedule, and the whole back end on a simulated
// two-lap drive: the true loop is accepted and cuts the error, an injected false loop is rejected.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "ffvo/postopt/chunk_schedule.h"
#include "ffvo/postopt/kitti_sim.h"
#include "ffvo/postopt/loop_detect.h"
#include "ffvo/postopt/metrics.h"
#include "ffvo/postopt/post_optimizer.h"
#include "ffvo/runtime/error.h"

using namespace ffvo::postopt;

TEST(LoopDetect, FindsRevisitWithGapAndSuppression) {
  const int n = 1000, dim = 32;
  std::mt19937_64 rng(2);
  std::normal_distribution<float> g;
  std::vector<float> f(size_t(n) * dim);
  for (auto& v : f) v = g(rng);
  for (int i = 800; i < 850; ++i)  // frames 800..849 revisit 100..149
    for (int k = 0; k < dim; ++k) f[size_t(i) * dim + size_t(k)] = f[size_t(i - 700) * dim + size_t(k)] + 0.1f * g(rng);
  for (int i = 1; i < 30; ++i)  // 30..59 look like 0..29, but too close in time to be a loop
    for (int k = 0; k < dim; ++k) f[size_t(i + 30) * dim + size_t(k)] = f[size_t(i) * dim + size_t(k)];
  std::vector<int64_t> frames(n);
  for (int i = 0; i < n; ++i) frames[size_t(i)] = i;
  LoopDetectOptions opt;
  opt.min_gap = 240;
  opt.nms_radius = 25;
  std::vector<LoopCandidate> c = detect_loops(f, dim, frames, opt);
  ASSERT_FALSE(c.empty());
  for (const auto& l : c) {
    EXPECT_GE(l.later, 800);
    EXPECT_LT(l.later, 850);
    EXPECT_EQ(l.later - l.earlier, 700);
    EXPECT_GE(l.similarity, opt.min_similarity);
  }
  EXPECT_LE(c.size(), 3u);  // 50 matching frames, suppressed within 25 frames of each other
  for (size_t a = 0; a < c.size(); ++a)
    for (size_t b = a + 1; b < c.size(); ++b) EXPECT_GT(std::llabs(c[a].later - c[b].later), 25);
  EXPECT_GE(c[0].similarity, c.back().similarity);
  EXPECT_THROW(detect_loops(std::vector<float>(10), dim, frames, opt), ffvo::Error);
}

TEST(ChunkSchedule, KittiZeroDefaults) {
  std::vector<FrameRange> r = chunk_ranges(4541, 120, 60);
  ASSERT_EQ(r.size(), 75u);
  EXPECT_EQ(r[0].begin, 0);
  EXPECT_EQ(r.back().end, 4541);
  std::vector<int> cover(4541, 0);
  for (size_t k = 0; k < r.size(); ++k) {
    if (k > 0) {
      EXPECT_EQ(r[k - 1].end - r[k].begin, 60);
    }
    for (int64_t f = r[k].begin; f < r[k].end; ++f) ++cover[size_t(f)];
  }
  for (int c : cover) {
    EXPECT_GE(c, 1);
    EXPECT_LE(c, 2);
  }
  EXPECT_EQ(chunk_ranges(50, 120, 60).size(), 1u);
  EXPECT_THROW(chunk_ranges(100, 120, 61), ffvo::Error);
  EXPECT_THROW(chunk_ranges(0, 120, 60), ffvo::Error);
}

namespace {

// Two laps of a 60 m x 40 m rounded rectangle at 1 m per frame, KITTI camera axes (y down).
Trajectory two_laps() {
  Trajectory t;
  const double R = 12;
  std::vector<Eigen::Vector2d> pts;
  for (int lap = 0; lap < 2; ++lap)
    for (double s = 0; s < 1; s += 1.0 / 180) {
      double a = 2 * M_PI * s;
      pts.emplace_back(30 * std::cos(a) + R * std::cos(3 * a) * 0.1, 20 * std::sin(a));
    }
  for (size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d d = pts[(i + 1) % pts.size()] - pts[i];
    double yaw = std::atan2(d.x(), d.y());
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
    p.translation() = Eigen::Vector3d(pts[i].x(), 0, pts[i].y());
    t.poses.push_back(p);
  }
  return t;
}

SimNoise drifting() {
  SimNoise nz;
  nz.scale_ramp = 0.04;
  nz.yaw_rate_deg = 0.03;
  return nz;
}

// The two laps as simulated chunks of 60 frames sharing 30, with scale and yaw drift.
struct TwoLapsRun {
  Trajectory gt = two_laps();
  KittiChunkSimulator sim{gt, drifting(), 9};
  std::vector<ChunkData> chunks;
  TwoLapsRun() {
    for (const FrameRange& r : chunk_ranges(int64_t(gt.size()), 60, 30))
      chunks.push_back(sim.sequential_chunk(int64_t(chunks.size()), r.begin, r.end));
  }
};

}  // namespace

TEST(PostOptimizer, SimulatedTwoLapsLoopClosesAndFalseLoopIsRejected) {
  TwoLapsRun run2;
  const Trajectory& gt = run2.gt;
  KittiChunkSimulator& sim = run2.sim;
  const std::vector<ChunkData>& chunks = run2.chunks;
  int64_t loop_id = 0;
  PostoptOptions opt;
  opt.detect.min_gap = 120;
  LoopRunner runner = [&](const std::vector<int64_t>& frames) -> std::optional<ChunkData> {
    return sim.loop_chunk(loop_id++, frames);
  };
  auto run = [&](bool loops, const std::vector<LoopCandidate>& extra, PostoptReport* rep) {
    PostoptOptions o = opt;
    o.loops = loops;
    PostOptimizer po(o, [&](int64_t id) { return chunks[size_t(id)]; }, runner);
    size_t streamed = 0;
    po.on_final_frames([&](const std::vector<int64_t>& f, const std::vector<Eigen::Isometry3d>&) { streamed += f.size(); });
    for (const auto& c : chunks) po.add_chunk(c);
    po.add_loop_candidates(extra);
    *rep = po.finish();
    EXPECT_EQ(streamed, gt.size());  // every frame's odometry pose was streamed out exactly once
    return po.frame_poses();
  };
  auto ate = [&](const Trajectory& t) {
    return error_stats(ape_errors(gt, apply_alignment(t, alignment_transform(t, gt, Alignment::kSim3)),
                                  PoseRelation::kTranslation)).rmse;
  };
  PostoptReport r0, r1;
  const double e_odo = ate(run(false, {}, &r0));
  // A false loop: frames on opposite sides of the loop, far apart and not co-visible.
  ASSERT_FALSE(sim.covisible(300, 45));
  const double e_loop = ate(run(true, {{300, 45, 0.99}}, &r1));
  size_t accepted_true = 0, injected_rejected = 0, injected = 0;
  for (const auto& l : r1.loops) {
    if (l.injected) {
      ++injected;
      injected_rejected += l.verdict != "accepted";
    } else {
      accepted_true += l.verdict == "accepted";
    }
  }
  EXPECT_EQ(injected, 1u);
  EXPECT_EQ(injected_rejected, 1u);
  EXPECT_GE(accepted_true, 1u);
  EXPECT_LT(e_loop, 0.5 * e_odo) << "odometry " << e_odo << " m, with loops " << e_loop << " m";
}

TEST(PostOptimizer, RefusesOutOfOrderOrInconsistentChunks) {
  Trajectory gt = two_laps();
  KittiChunkSimulator sim(gt, SimNoise(), 3);
  PostOptimizer po(PostoptOptions(), [&](int64_t id) { return sim.sequential_chunk(id, id * 30, id * 30 + 60); }, nullptr);
  EXPECT_THROW(po.add_chunk(sim.sequential_chunk(1, 30, 90)), ffvo::Error);  // chunk 0 first
  po.add_chunk(sim.sequential_chunk(0, 0, 60));
  EXPECT_THROW(po.add_chunk(sim.sequential_chunk(1, 70, 130)), ffvo::Error);  // no shared frames
}

TEST(PostOptimizer, LiveLoopsGiveFinishPosesAndChangeNothing) {
  TwoLapsRun run2;
  KittiChunkSimulator& sim = run2.sim;
  const std::vector<ChunkData>& chunks = run2.chunks;
  // A caching runner, as the pipeline's (the store): the same frames give the same loop chunk.
  std::map<std::vector<int64_t>, ChunkData> cache;
  LoopRunner runner = [&](const std::vector<int64_t>& frames) -> std::optional<ChunkData> {
    auto it = cache.find(frames);
    if (it == cache.end()) it = cache.emplace(frames, sim.loop_chunk(int64_t(cache.size()), frames)).first;
    return it->second;
  };
  PostoptOptions opt;
  opt.detect.min_gap = 120;
  auto same = [](const Trajectory& a, const Trajectory& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
      if (!(a.poses[i].matrix() == b.poses[i].matrix())) return false;
    return true;
  };
  // Without live passes.
  PostOptimizer plain(opt, [&](int64_t id) { return chunks[size_t(id)]; }, runner);
  for (const auto& c : chunks) plain.add_chunk(c);
  const LiveLoops at_end = plain.live_loops();
  const PostoptReport& rep = plain.finish();
  size_t accepted = 0;
  for (const auto& l : rep.loops) accepted += l.verdict == "accepted";
  ASSERT_GE(accepted, 1u);
  EXPECT_EQ(at_end.accepted, accepted);
  EXPECT_TRUE(same(at_end.poses, plain.frame_poses())) << "live_loops after the last chunk != finish()";
  // With a live pass after every chunk: the passes see the loop before the end and leave the
  // final result bitwise as it was.
  PostOptimizer live(opt, [&](int64_t id) { return chunks[size_t(id)]; }, runner);
  size_t first_seen = 0;
  for (const auto& c : chunks) {
    live.add_chunk(c);
    LiveLoops l = live.live_loops();
    EXPECT_EQ(l.chunks, size_t(c.id + 1));
    EXPECT_EQ(l.poses.size(), size_t(c.frames.back() + 1));
    if (l.accepted > 0 && first_seen == 0) first_seen = l.chunks;
  }
  EXPECT_GT(first_seen, 0u);
  EXPECT_LT(first_seen, chunks.size()) << "the loop was first closed only by the last chunk";
  live.finish();
  EXPECT_TRUE(same(live.frame_poses(), plain.frame_poses()));
}
