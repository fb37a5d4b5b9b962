// A persistent thread pool. Work is split into tasks claimed from an atomic counter, so a
// descheduled thread never holds up the others; workers spin briefly, then sleep (pure spinning
// loses 25-70% on these shared cores, see spec/runtime.md). Kernels make their results
// independent of which thread ran which task, so outputs are bitwise equal at any thread count.
#pragma once
#include <cstdint>
#include <utility>

namespace ffvo {

class ThreadPool {
 public:
  using TaskFn = void (*)(void* ctx, int64_t task, int thread);

  // n_threads <= 0: the process's CPU affinity count (sched_getaffinity).
  explicit ThreadPool(int n_threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Out of line: per-ISA kernel files call it (runtime/kernels/isa_local.h).
  int n_threads() const;

  // Runs fn(ctx, task, thread) for task in [0, n_tasks); thread in [0, n_threads()).
  // The calling thread takes part. Returns when all tasks are done. Not re-entrant.
  void run(int64_t n_tasks, TaskFn fn, void* ctx);

  // parallel_for(n, [&](int64_t task, int thread) { ... });
  template <class F>
  void parallel_for(int64_t n_tasks, F&& f) {
    run(n_tasks, [](void* c, int64_t t, int th) { (*static_cast<F*>(c))(t, th); },
        const_cast<void*>(static_cast<const void*>(&f)));
  }

  // Process-wide default pool (FFVO_THREADS env, else the affinity count).
  static ThreadPool& global();

 private:
  struct Impl;
  Impl* impl_;
  int n_threads_;
};

// Runs on `pool` if non-null, else serially on the calling thread.
template <class F>
inline void parallel_for(ThreadPool* pool, int64_t n_tasks, F&& f) {
  if (pool && pool->n_threads() > 1 && n_tasks > 1) {
    pool->parallel_for(n_tasks, std::forward<F>(f));
  } else {
    for (int64_t t = 0; t < n_tasks; ++t) f(t, 0);
  }
}

}  // namespace ffvo
