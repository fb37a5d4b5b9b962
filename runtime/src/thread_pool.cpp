// Persistent pool. A run is published by bumping a generation counter; tasks are claimed with
// fetch_add and the run is over when every TASK is done, not when every worker has checked in:
// on these shared vCPUs a worker may sleep through a whole run (descheduled by the host), and
// waiting for it to wake would stall the caller for milliseconds after the work is finished.
//
// Publishing safely without waiting for late workers: the generation is odd while the caller
// rewrites the run's fields, and a worker announces itself in `inside` before it re-checks the
// (even) generation it is about to drain (a Dekker-style handshake, all seq_cst). The caller
// waits for `inside` to drain to zero before touching the fields, and a late worker that gets
// in finds every task of its old run already claimed, so it leaves at once.
//
// Waiting spins for ~30 µs, then sleeps on a condition variable: pure spinning lost 25-70 %
// on two shared vCPUs (spec/runtime.md 2.3), while a short spin catches back-to-back runs.
#include "ffvo/runtime/thread_pool.h"

#include <atomic>
#include <chrono>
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

inline void cpu_relax() {
#if defined(__x86_64__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  __asm__ volatile("yield");
#endif
}

// Spins until pred() or the spin budget is spent; true when pred() held.
template <class Pred>
bool spin_until(Pred pred) {
  constexpr auto kSpin = std::chrono::microseconds(30);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0;; ++i) {
    if (pred()) return true;
    cpu_relax();
    if ((i & 63) == 63 && std::chrono::steady_clock::now() - t0 > kSpin) return pred();
  }
}
}  // namespace

struct ThreadPool::Impl {
  std::vector<std::thread> workers;
  std::mutex mu;
  std::condition_variable cv_work, cv_done;
  std::atomic<uint64_t> generation{0};  // even: published run; odd: caller rewriting fields
  std::atomic<int> inside{0};           // workers between the generation re-check and leaving
  std::atomic<int64_t> next{0}, done{0};
  int sleeping = 0;                     // workers waiting on cv_work (under mu)
  bool waiting_done = false;            // caller waiting on cv_done (under mu)
  int64_t n_tasks = 0;
  TaskFn fn = nullptr;
  void* ctx = nullptr;
  bool stop = false;

  void drain(int thread) {
    for (;;) {
      const int64_t t = next.fetch_add(1, std::memory_order_relaxed);
      if (t >= n_tasks) return;
      fn(ctx, t, thread);
      if (done.fetch_add(1, std::memory_order_acq_rel) + 1 == n_tasks && thread != 0) {
        std::lock_guard<std::mutex> lk(mu);
        if (waiting_done) cv_done.notify_one();
      }
    }
  }

  void worker(int thread) {
    uint64_t seen = 0;
    for (;;) {
      auto fresh = [&] {
        const uint64_t g = generation.load(std::memory_order_seq_cst);
        return g != seen && (g & 1) == 0;
      };
      if (!spin_until(fresh)) {
        std::unique_lock<std::mutex> lk(mu);
        ++sleeping;
        cv_work.wait(lk, [&] { return stop || fresh(); });
        --sleeping;
        if (stop) return;
      }
      const uint64_t g = generation.load(std::memory_order_seq_cst);
      if (g & 1) continue;
      inside.fetch_add(1, std::memory_order_seq_cst);
      if (generation.load(std::memory_order_seq_cst) != g) {  // a new run is being set up
        inside.fetch_sub(1, std::memory_order_seq_cst);
        continue;
      }
      seen = g;
      drain(thread);
      inside.fetch_sub(1, std::memory_order_seq_cst);
    }
  }
};

int ThreadPool::n_threads() const { return n_threads_; }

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
  const uint64_t g = m.generation.load(std::memory_order_relaxed);  // even: only run() writes it
  m.generation.store(g + 1, std::memory_order_seq_cst);
  // Late workers leave at once; yield if one was descheduled inside its (empty) drain.
  auto nobody_inside = [&] { return m.inside.load(std::memory_order_seq_cst) == 0; };
  while (!spin_until(nobody_inside)) std::this_thread::yield();
  m.n_tasks = n_tasks;
  m.fn = fn;
  m.ctx = ctx;
  m.next.store(0, std::memory_order_relaxed);
  m.done.store(0, std::memory_order_relaxed);
  bool wake;
  {
    std::lock_guard<std::mutex> lk(m.mu);
    m.generation.store(g + 2, std::memory_order_seq_cst);
    wake = m.sleeping > 0;
  }
  if (wake) m.cv_work.notify_all();
  m.drain(0);
  auto finished = [&] { return m.done.load(std::memory_order_acquire) == n_tasks; };
  if (spin_until(finished)) return;
  std::unique_lock<std::mutex> lk(m.mu);
  m.waiting_done = true;
  m.cv_done.wait(lk, finished);
  m.waiting_done = false;
}

ThreadPool& ThreadPool::global() {
  static ThreadPool pool([] {
    const char* s = std::getenv("FFVO_THREADS");
    return s ? std::atoi(s) : 0;
  }());
  return pool;
}

}  // namespace ffvo
