// The thread pool under the patterns the GEMM driver produces: back-to-back runs (workers
// still spinning), runs after idle gaps (workers asleep), a run finished by the caller alone
// while a worker is slow, and uneven task costs.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "ffvo/runtime/thread_pool.h"

using namespace ffvo;

TEST(GemmThreadPool, BackToBackAndAfterSleepEveryTaskOnce) {
  ThreadPool pool(3);
  for (int round = 0; round < 300; ++round) {
    const int64_t n = 1 + (round * 7) % 41;
    std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
    for (auto& h : hits) h = 0;
    pool.parallel_for(n, [&](int64_t t, int) { hits[size_t(t)]++; });
    for (int64_t t = 0; t < n; ++t) ASSERT_EQ(hits[size_t(t)].load(), 1) << "round " << round;
    if (round % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // workers sleep
  }
}

TEST(GemmThreadPool, SlowTaskDoesNotLoseOthers) {
  ThreadPool pool(2);
  std::atomic<int64_t> sum{0};
  for (int r = 0; r < 50; ++r) {
    pool.parallel_for(8, [&](int64_t t, int) {
      if (t == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
      sum += t + 1;
    });
  }
  EXPECT_EQ(sum.load(), 50 * 36);
}

TEST(GemmThreadPool, RunReturnsOnlyAfterAllTasksFinished) {
  ThreadPool pool(3);
  for (int r = 0; r < 200; ++r) {
    std::atomic<int> finished{0};
    pool.parallel_for(5, [&](int64_t t, int) {
      if (t % 2) std::this_thread::yield();
      finished++;
    });
    ASSERT_EQ(finished.load(), 5);
  }
}
