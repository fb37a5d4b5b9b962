// Core runtime pieces: CPU detection and the ISA cap, the thread pool, fp16/bf16 conversions,
// atomic file writes.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <vector>

#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/half.h"
#include "ffvo/runtime/thread_pool.h"

using namespace ffvo;

TEST(Cpu, ActiveLevelNeverExceedsDetected) {
  EXPECT_LE(int(active_isa()), int(detected_isa()));
  std::printf("detected %s, active %s (%s)\n", isa_name(detected_isa()), isa_name(active_isa()),
              cpu_features().brand.c_str());
  Isa saved = active_isa();
  set_max_isa(Isa::Generic);
  EXPECT_EQ(active_isa(), Isa::Generic);
  set_max_isa(saved);
  EXPECT_EQ(active_isa(), saved);
}

TEST(Cpu, ParseIsaNames) {
  Isa v;
  for (int i = 0; i <= int(Isa::Bf16); ++i) {
    ASSERT_TRUE(parse_isa(isa_name(Isa(i)), &v));
    EXPECT_EQ(int(v), i);
  }
  EXPECT_FALSE(parse_isa("sse9", &v));
}

TEST(ThreadPool, EveryTaskRunsOnceAtAnyThreadCount) {
  for (int threads : {1, 2, 3, 7}) {
    ThreadPool pool(threads);
    for (int64_t n : {1, 2, 13, 1000}) {
      std::vector<std::atomic<int>> hits(n);
      for (auto& h : hits) h = 0;
      std::atomic<int> bad_thread{0};
      pool.parallel_for(n, [&](int64_t t, int th) {
        hits[t]++;
        if (th < 0 || th >= threads) bad_thread++;
      });
      for (int64_t t = 0; t < n; ++t) ASSERT_EQ(hits[t].load(), 1) << "threads " << threads << " n " << n;
      EXPECT_EQ(bad_thread.load(), 0);
    }
  }
}

TEST(ThreadPool, ManyShortRunsDoNotLoseWakeups) {
  ThreadPool pool(2);
  std::atomic<int64_t> sum{0};
  for (int r = 0; r < 20000; ++r) pool.parallel_for(3, [&](int64_t t, int) { sum += t; });
  EXPECT_EQ(sum.load(), 20000 * 3);
}

TEST(Half, Bf16RoundsToNearestEven) {
  EXPECT_EQ(f32_to_bf16(1.0f), 0x3f80);
  EXPECT_EQ(bf16_to_f32(0x3f80), 1.0f);
  // 1 + 2^-8 is exactly half way between bf16 1.0 and 1.0078125: ties to even -> 1.0
  EXPECT_EQ(f32_to_bf16(1.00390625f), 0x3f80);
  EXPECT_EQ(f32_to_bf16(1.01171875f), 0x3f82);
  EXPECT_TRUE(std::isnan(bf16_to_f32(f32_to_bf16(NAN))));
}

TEST(Half, F16RoundTripsEveryHalf) {
  for (uint32_t h = 0; h < 65536; ++h) {
    uint16_t x = uint16_t(h);
    float f = f16_to_f32(x);
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(f16_to_f32(f32_to_f16(f))));
      continue;
    }
    ASSERT_EQ(f32_to_f16(f), x) << "half 0x" << std::hex << h;
  }
  EXPECT_EQ(f32_to_f16(65520.0f), 0x7c00);   // rounds to inf
  EXPECT_EQ(f32_to_f16(65519.0f), 0x7bff);   // largest finite
  EXPECT_EQ(f16_to_f32(0x0001), std::ldexp(1.0f, -24));
}

TEST(AtomicFile, CommitReplacesAndAbandonLeavesNothing) {
  std::string dir = std::string(::testing::TempDir()) + "ffvo_atomic";
  make_dirs(dir + "/a/b");
  std::string p = dir + "/a/b/out.txt";
  write_file_atomic(p, "first");
  {
    AtomicFile f(p);
    f.write("second, abandoned");
  }  // no commit
  std::ifstream in(p);
  std::string s((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(s, "first");
  EXPECT_THROW(write_file_atomic(dir + "/missing/x.txt", "x"), Error);
}
