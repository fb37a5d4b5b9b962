// LayerNorm -> per-token quantize (ffvo::layer_norm_quantize_rows) on M x D f32 rows, against a
// read-only pass over the same f32 bytes timed in the same process (interleaved repetitions, so
// both see the same machine state), at the active ISA level and at generic.
//
//   bench_rows [--threads 1] [--reps 5] [--m 8192] [--d 1024]
//
// GB/s counts the f32 input bytes (the read pass reads exactly those); "in+out" adds the u8 rows
// and per-row scale / zero. ratio = read-pass time / LayerNorm-quantize time: 100 % would be a
// kernel as fast as merely reading its input once. Both by the wall clock and per process-CPU
// second (on a shared host the wall clock includes the slices neighbours take).
#include <time.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bench_util.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/ops.h"
#include "ffvo/runtime/thread_pool.h"
#include "vmath_kernels.h"

using namespace ffvo;
using namespace ffvo_bench;

int main(int argc, char** argv) {
  int threads = 1, reps = 5;
  int64_t m = 8192, d = 1024;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--threads") threads = std::atoi(v);
    else if (k == "--reps") reps = std::atoi(v);
    else if (k == "--m") m = std::atoll(v);
    else if (k == "--d") d = std::atoll(v);
    else {
      std::fprintf(stderr, "usage: bench_rows [--threads N] [--reps R] [--m M] [--d D]\n");
      return 2;
    }
  }
  if (threads < 1 || reps < 1 || m < 1 || d < 1) return 2;
  std::unique_ptr<ThreadPool> pool_owner;
  if (threads > 1) pool_owner.reset(new ThreadPool(threads));
  ThreadPool* pool = pool_owner.get();

  const int64_t kp = quant_k_padded(d);
  std::vector<float> x(static_cast<size_t>(m * d)), g(static_cast<size_t>(d)), b(static_cast<size_t>(d));
  uint32_t s = 12345;
  auto next = [&] {
    s = s * 1664525u + 1013904223u;
    return float(int32_t(s >> 8) - (1 << 23)) * (1.0f / float(1 << 23));  // [-1, 1)
  };
  for (float& v : x) v = 3.0f * next() + 0.5f;
  for (float& v : g) v = 1.0f + 0.2f * next();
  for (float& v : b) v = 0.1f * next();
  std::vector<uint8_t> q(static_cast<size_t>(m * kp));
  std::vector<float> sc(static_cast<size_t>(m));
  std::vector<int32_t> zp(static_cast<size_t>(m));
  QuantizedRows qr{q.data(), sc.data(), zp.data(), m, d, kp, kp};
  const double in_bytes = double(m) * double(d) * 4;
  const double all_bytes = in_bytes + double(m) * (double(kp) + 8);

  // Read-only pass: rows split over threads in tasks of 64 rows, 16 f32 partial sums per row.
  std::vector<double> sums(static_cast<size_t>(m));
  auto read_pass = [&] {
    parallel_for(pool, (m + 63) / 64, [&](int64_t task, int) {
      const int64_t r1 = task * 64 + 64 < m ? task * 64 + 64 : m;
      for (int64_t row = task * 64; row < r1; ++row) {
        const float* xr = x.data() + row * d;
        float acc[16] = {0};
        int64_t j = 0;
        for (; j + 16 <= d; j += 16)
          for (int u = 0; u < 16; ++u) acc[u] += xr[j + u];
        for (; j < d; ++j) acc[0] += xr[j];
        double tot = 0;
        for (float v : acc) tot += v;
        sums[size_t(row)] = tot;
      }
    });
  };

  std::printf("# bench_rows: layer_norm_quantize_rows %lld x %lld f32, %d thread(s), %d reps "
              "(medians), detected ISA %s\n",
              (long long)m, (long long)d, threads, reps, isa_name(detected_isa()));
  std::printf("| rows | threads | LN->quant GB/s (f32 in) | in+out GB/s | read-only GB/s | ratio "
              "| cpu: LN->quant GB/s | cpu: read-only GB/s | cpu: ratio |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  const Isa levels[] = {active_isa(), Isa::Generic};
  const int n_levels = active_isa() == Isa::Generic ? 1 : 2;
  double check = 0;
  for (int li = 0; li < n_levels; ++li) {
    set_max_isa(levels[li]);
    std::vector<double> lw, lc, rw, rc;
    for (int r = 0; r < reps; ++r) {
      const Timing tr = time_call(read_pass, 0.3);
      const Timing tl = time_call(
          [&] { layer_norm_quantize_rows(x.data(), d, m, d, g.data(), b.data(), 1e-6f, &qr, pool); },
          0.3);
      rw.push_back(tr.wall);
      rc.push_back(tr.cpu);
      lw.push_back(tl.wall);
      lc.push_back(tl.cpu);
    }
    const double l_w = stats_of(lw).median, r_w = stats_of(rw).median;
    const double l_c = stats_of(lc).median, r_c = stats_of(rc).median;
    std::printf("| %s | %d | %.2f | %.2f | %.2f | %.1f %% | %.2f | %.2f | %.1f %% |\n",
                kern::row_kernels().name, threads, in_bytes / l_w * 1e-9, all_bytes / l_w * 1e-9,
                in_bytes / r_w * 1e-9, 100.0 * r_w / l_w, in_bytes / l_c * 1e-9,
                in_bytes / r_c * 1e-9, 100.0 * r_c / l_c);
    std::fflush(stdout);
    for (int64_t i = 0; i < m; i += 97) check += sums[size_t(i)] + q[size_t(i * kp)];
  }
  set_max_isa(Isa::Bf16);  // back to the detected level (FFVO_MAX_ISA still caps it)
  std::printf("# checksum %.6g\n", check);
  return 0;
}
