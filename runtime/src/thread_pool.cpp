// Persistent pool: one generation counter wakes the workers; tasks are claimed with fetch_add.
// Waiting spins for a short, bounded time and then sleeps on a condition variable, because on
// two shared vCPUs a spinning waiter steals the slice its partner needs (spec/runtime.md 2.3).
#include "ffvo/runtime/thread_pool.h"

#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#include <sched.h>

namespace ffvo {

namespace {
int affinity_count() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  unsigned h = std::thread::hardware_concurrency();
  return h ? int(h) : 1;
}
constexpr int kSpinIters = 2000;  // ~10-50 us of pause loops before sleeping
inline void cpu_relax() {
#if defined(__x86_64__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  __asm__ volatile("yield");
#endif
}
}  // namespace

struct ThreadPool::Impl {
  std::vector<std::thread> workers;
  std::mutex mu;
  std::condition_variable cv_work, cv_done;
  std::atomic<uint64_t> generation{0};
  std::atomic<int64_t> next{0};
  std::atomic<int> active{0};
  int64_t n_tasks = 0;
  TaskFn fn = nullptr;
  void* ctx = nullptr;
  bool stop = false;

  void drain(int thread) {
    for (;;) {
      int64_t t = next.fetch_add(1, std::memory_order_relaxed);
      if (t >= n_tasks) break;
      fn(ctx, t, thread);
    }
  }

  void worker(int thread) {
    uint64_t seen = 0;
    for (;;) {
      uint64_t g = 0;
      for (int i = 0; i < kSpinIters; ++i) {
        g = generation.load(std::memory_order_acquire);
        if (g != seen) break;
        cpu_relax();
      }
      if (g == seen) {
        std::unique_lock<std::mutex> lk(mu);
        cv_work.wait(lk, [&] { return stop || generation.load() != seen; });
        if (stop) return;
        g = generation.load();
      }
      seen = g;
      drain(thread);
      if (active.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        std::lock_guard<std::mutex> lk(mu);
        cv_done.notify_one();
      }
    }
  }
};

ThreadPool::ThreadPool(int n_threads) : impl_(new Impl), n_threads_(n_threads > 0 ? n_threads : affinity_count()) {
  for (int i = 1; i < n_threads_; ++i) impl_->workers.emplace_back([this, i] { impl_->worker(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lk(impl_->mu);
    impl_->stop = true;
  }
  impl_->cv_work.notify_all();
  for (auto& t : impl_->workers) t.join();
  delete impl_;
}

void ThreadPool::run(int64_t n_tasks, TaskFn fn, void* ctx) {
  if (n_tasks <= 0) return;
  if (n_threads_ == 1 || n_tasks == 1) {
    for (int64_t t = 0; t < n_tasks; ++t) fn(ctx, t, 0);
    return;
  }
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lk(m.mu);
    m.n_tasks = n_tasks;
    m.fn = fn;
    m.ctx = ctx;
    m.next.store(0, std::memory_order_relaxed);
    m.active.store(n_threads_ - 1, std::memory_order_relaxed);
    m.generation.fetch_add(1, std::memory_order_release);
  }
  m.cv_work.notify_all();
  m.drain(0);
  for (int i = 0; i < kSpinIters; ++i) {
    if (m.active.load(std::memory_order_acquire) == 0) return;
    cpu_relax();
  }
  std::unique_lock<std::mutex> lk(m.mu);
  m.cv_done.wait(lk, [&] { return m.active.load(std::memory_order_acquire) == 0; });
}

ThreadPool& ThreadPool::global() {
  static ThreadPool pool([] {
    const char* s = std::getenv("FFVO_THREADS");
    return s ? std::atoi(s) : 0;
  }());
  return pool;
}

}  // namespace ffvo
