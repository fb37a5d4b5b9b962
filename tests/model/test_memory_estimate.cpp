// estimate_chunk_memory / plan_chunk_arena_bytes: the scheduler's number must be the Arena
// block a real Model::run reserves for the same chunk shape, an upper bound of what the pass
// uses, linear in the frames, and bad shapes must be refused with a clear error.
#include <gtest/gtest.h>

#include <vector>

#include "ffvo/model/memory_estimate.h"
#include "ffvo/runtime/error.h"
#include "model_test_util.h"

namespace ffvo::model {
namespace {

using testing_util::tiny_blob;

TEST(MemoryEstimate, ArenaPlanIsWhatARealRunReserves) {
  Model net(tiny_blob(Precision::Int8));
  for (int t : {3, 6}) {
    const Size2 in{112, 42};
    std::vector<float> frames(size_t(t) * 3 * in.width * in.height, 0.5f);
    net.run(frames.data(), t, in.height, in.width);
    const uint64_t plan = plan_chunk_arena_bytes(net.config(), t, in);
    EXPECT_EQ(net.arena_capacity(), plan) << "T=" << t;
    EXPECT_LE(net.arena_high_water(), plan) << "T=" << t;
  }
}

TEST(MemoryEstimate, TermsAddUpAndGrowWithFrames) {
  Model net(tiny_blob(Precision::Int8));
  const Size2 in{112, 42};
  ChunkMemoryEstimate a = estimate_chunk_memory(net.config(), 1000, 4, in);
  ChunkMemoryEstimate b = estimate_chunk_memory(net.config(), 1000, 8, in);
  EXPECT_EQ(a.weights_bytes, 1000u);
  EXPECT_EQ(a.peak_bytes(), a.weights_bytes + a.arena_bytes + a.chunk_io_bytes);
  EXPECT_EQ(b.chunk_io_bytes, 2 * a.chunk_io_bytes);  // every I/O buffer is per frame
  EXPECT_GT(b.arena_bytes, a.arena_bytes);
  // Input + points + conf: at least 10 floats per pixel per frame.
  EXPECT_GE(a.chunk_io_bytes, uint64_t(4) * 112 * 42 * 10 * 4);
}

TEST(MemoryEstimate, FullModelAtT120MatchesTheMeasuredArena) {
  // docs/perf_model.md 2: the full-width network's arena high-water at T=120, 518x154 was
  // 1,159 MiB (decoder features + global q/k/v + attention output) - the plan must cover it
  // without being wildly above (< 1.5x).
  ModelConfig full;
  full.pi3 = full_pi3_config();
  full.has_pose_decoder = true;
  full.pd = full_pose_decoder_config();
  const double mib = double(plan_chunk_arena_bytes(full, 120, {518, 154})) / (1 << 20);
  EXPECT_GE(mib, 1159.0);
  EXPECT_LT(mib, 1.5 * 1159.0);
}

TEST(MemoryEstimate, BadShapesAreRefused) {
  ModelConfig full;
  full.pi3 = full_pi3_config();
  auto message = [&](int t, Size2 in) -> std::string {
    try {
      plan_chunk_arena_bytes(full, t, in);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(0, {518, 154}).find("at least one frame"), std::string::npos);
  EXPECT_NE(message(8, {500, 154}).find("500x154"), std::string::npos);
  EXPECT_NE(message(8, {518, 0}).find("patch grid"), std::string::npos);
}

}  // namespace
}  // namespace ffvo::model
