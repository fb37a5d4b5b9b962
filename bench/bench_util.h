// Shared helpers for the bench executables: timing with min / median over repetitions, and
// thread-count control of the reference libraries (found at run time, so a bench links even
// where a library lacks the symbol).
#pragma once
#include <dlfcn.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <vector>

namespace ffvo_bench {

inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Mean seconds per call over at least `min_seconds` of calls, after one warm-up call.
inline double time_per_call(const std::function<void()>& fn, double min_seconds) {
  fn();
  int64_t calls = 0;
  const double t0 = now_s();
  double t = t0;
  do {
    fn();
    ++calls;
    t = now_s();
  } while (t - t0 < min_seconds);
  return (t - t0) / double(calls);
}

inline double cpu_now_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Wall and process-CPU seconds per call (after a warm-up call), over >= min_seconds of wall.
// On a shared host the wall clock includes the time slices neighbours take; CPU seconds do
// not, so work per CPU-second is the steadier efficiency figure. Pool threads that spin while
// waiting count as CPU time (a fair charge).
struct Timing { double wall, cpu; };
template <class F>
Timing time_call(F&& fn, double min_seconds) {
  fn();
  int64_t calls = 0;
  const double w0 = now_s(), c0 = cpu_now_s();
  double w = w0;
  do {
    fn();
    ++calls;
    w = now_s();
  } while (w - w0 < min_seconds);
  return {(w - w0) / double(calls), (cpu_now_s() - c0) / double(calls)};
}

struct Stats {
  double min = 0, median = 0;
};

inline Stats stats_of(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return s;
}

// OpenMP runtimes (oneDNN's) and OpenBLAS: set their thread counts if they are loaded.
inline void set_library_threads(int n) {
  using SetFn = void (*)(int);
  if (auto f = reinterpret_cast<SetFn>(dlsym(RTLD_DEFAULT, "omp_set_num_threads"))) f(n);
  if (auto f = reinterpret_cast<SetFn>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(n);
}

inline const char* openblas_core_name() {
  using NameFn = char* (*)();
  if (auto f = reinterpret_cast<NameFn>(dlsym(RTLD_DEFAULT, "openblas_get_corename"))) return f();
  return "n/a";
}

}  // namespace ffvo_bench
