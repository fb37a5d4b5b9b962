// Flash-attention benchmark: ffvo::attention() at head_dim 64, f32, bf16 and int8, against the
// register-loop peak of the arithmetic each kernel uses (ffvo/runtime/peak.h, picked from the
// kernel's name: FMA ymm / zmm or NEON fmla for f32; vdpbf16ps, or TDPBF16PS where the bf16
// kernel runs on AMX tiles) measured in the same process right before each block (the host is
// shared; % of peak is the figure that survives the noise). Also LayerNorm -> per-token
// quantize in GB/s.
//
//   bench_attention [--threads 1,2] [--reps 3] [--n 8192] [--heads 1] [--ld 3072]
//                   [--only f32|bf16|int8]
//
// q, k and v are column slices of one qkv buffer with row stride --ld (3072 = a 16-head
// model's fused qkv output), as the model calls it.
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_util.h"
#include "ffvo/runtime/attention.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/ops.h"
#include "ffvo/runtime/thread_pool.h"
#include "peak.h"

using namespace ffvo;
using namespace ffvo_bench;

namespace {

std::vector<int> parse_ints(const std::string& s) {
  std::vector<int> v;
  size_t i = 0;
  while (i < s.size()) {
    size_t j = s.find(',', i);
    if (j == std::string::npos) j = s.size();
    v.push_back(std::atoi(s.substr(i, j - i).c_str()));
    i = j + 1;
  }
  return v;
}


// Single-thread peak in G(FL)OP per CPU-second.
double peak_per_cpu_second(PeakKind k) {
  if (!peak_available(k)) return 0;
  int64_t iters = 1 << 16;
  for (;;) {
    const double c0 = cpu_now_s();
    const double ops = run_peak_loop(k, iters);
    const double dc = cpu_now_s() - c0;
    if (dc > 0.1) return ops / dc * 1e-9;
    iters *= 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> threads = {1, 2};
  int reps = 3, heads = 1;
  std::string only;  // "f32", "bf16" or "int8": run one precision (for profiling)
  int64_t n = 8192, ld = 3072;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--threads") threads = parse_ints(v);
    else if (k == "--reps") reps = std::atoi(v.c_str());
    else if (k == "--n") n = std::atoll(v.c_str());
    else if (k == "--heads") heads = std::atoi(v.c_str());
    else if (k == "--ld") ld = std::atoll(v.c_str());
    else if (k == "--only") only = v;
    else {
      std::fprintf(stderr, "bench_attention: unknown flag %s\n", k.c_str());
      return 2;
    }
  }
  const int hd = 64;
  if (ld < 3 * heads * hd) ld = 3 * heads * hd;
  const bool have_bf16 = detected_isa() >= Isa::Bf16;
  std::printf("cpu: %s; isa %s; f32 kernel %s; bf16 kernel %s; int8 kernel %s\n",
              cpu_features().brand.c_str(), isa_name(active_isa()),
              attention_kernel_name(AttnPrecision::F32), attention_kernel_name(AttnPrecision::BF16),
              attention_kernel_name(AttnPrecision::INT8));

  std::vector<float> qkv(size_t(n * ld)), out(size_t(n * heads * hd));
  // Cheap deterministic values in [-1, 1) (a normal RNG over 100 MB took longer than the runs).
  uint32_t state = 12345u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return float(int32_t(state)) * (1.0f / 2147483648.0f);
  };
  for (float& x : qkv) x = next();
  AttentionArgs a;
  a.q = qkv.data();
  a.k = qkv.data() + heads * hd;
  a.v = qkv.data() + 2 * heads * hd;
  a.o = out.data();
  a.ld_q = a.ld_k = a.ld_v = ld;
  a.ld_o = heads * hd;
  a.n_q = a.n_kv = n;
  a.heads = heads;
  a.head_dim = hd;
  a.scale = 0.125f;
  const double flops = attention_flops(a);

  std::printf("\nwall: GFLOP/s by the wall clock, peak = the register loop on the same number of threads;\n"
              "cpu: GFLOP per CPU-second (per busy core), peak = one thread's loop per CPU-second.\n");
  std::printf("\n| test | threads | wall min | wall median | wall peak | wall %% | cpu median | cpu peak | cpu %% |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (int t : threads) {
    ThreadPool pool(t);
    for (AttnPrecision p : {AttnPrecision::F32, AttnPrecision::BF16, AttnPrecision::INT8}) {
      if (p == AttnPrecision::BF16 && !have_bf16) continue;
      if (p == AttnPrecision::INT8 && !attention_int8_fast()) continue;  // no emulation timings
      if (!only.empty() && only != attention_precision_name(p)) continue;
      a.precision = p;
      // Each kernel against the peak of the instruction it computes with. The int8 kernel runs
      // q.k^T (half the FLOPs) on vpdpbusd and p.v on FMA (vdpbf16ps at the Bf16 level): its
      // peak is the rate with both halves at their loops' peaks, 2 / (1 / vnni + 1 / pv).
      const PeakKind pk = peak_for_attention(p);
      const bool mixed = p == AttnPrecision::INT8;
      const bool pv_bf16 = mixed && attention_int8_pv_bf16();
      const PeakKind pf = pv_bf16 ? PeakKind::Avx512Bf16 : peak_for_attention(AttnPrecision::F32);
      auto combine = [&](double vnni, double fma) { return mixed ? 2.0 / (1.0 / vnni + 1.0 / fma) : vnni; };
      std::vector<double> gf, gc, peaks, cpeaks;
      for (int r = 0; r < reps; ++r) {  // peak and kernel interleaved, rep by rep
        peaks.push_back(combine(measure_peak(pk, t, 0.2), mixed ? measure_peak(pf, t, 0.2) : 0));
        cpeaks.push_back(combine(peak_per_cpu_second(pk), mixed ? peak_per_cpu_second(pf) : 0));
        const Timing tm = time_call([&] { attention(a, &pool); }, 0.3);
        gf.push_back(flops / tm.wall * 1e-9);
        gc.push_back(flops / tm.cpu * 1e-9);
      }
      const Stats g = stats_of(gf), c = stats_of(gc), pw = stats_of(peaks), pc = stats_of(cpeaks);
      const std::string peak_name =
          mixed ? std::string(peak_kind_name(pk)) + "+" + peak_kind_name(pf) : peak_kind_name(pk);
      std::printf("| attention %s (%s, peak %s) %lldx%lld hd64 heads %d | %d | %.1f | %.1f | %.1f | %.1f %% | %.1f | %.1f | %.1f %% |\n",
                  attention_precision_name(p), attention_kernel_name(p), peak_name.c_str(),
                  (long long)n, (long long)n, heads, t,
                  g.min, g.median, pw.median, 100.0 * g.median / pw.median, c.median, pc.median,
                  100.0 * c.median / pc.median);
      std::fflush(stdout);
    }
    // LayerNorm -> quantize, 8192 x 1024 (bytes: f32 in + u8 out + per-row scale/zero).
    const int64_t m = 8192, d = 1024, kp = quant_k_padded(d);
    std::vector<float> x(size_t(m * d)), g(size_t(d), 1.0f), b(size_t(d), 0.0f);
    for (float& v : x) v = next();
    std::vector<uint8_t> q(size_t(m * kp));
    std::vector<float> sc(static_cast<size_t>(m));
    std::vector<int32_t> zp(static_cast<size_t>(m));
    QuantizedRows qr{q.data(), sc.data(), zp.data(), m, d, kp, kp};
    const double bytes = double(m) * (double(d) * 4 + double(kp) + 8);
    std::vector<double> gbs, gbc;
    for (int r = 0; r < reps; ++r) {
      const Timing tm = time_call(
          [&] { layer_norm_quantize_rows(x.data(), d, m, d, g.data(), b.data(), 1e-6f, &qr, &pool); }, 0.3);
      gbs.push_back(bytes / tm.wall * 1e-9);
      gbc.push_back(bytes / tm.cpu * 1e-9);
    }
    // Same-process bandwidth reference: one read-only pass over x (rows split as above), the
    // ceiling a one-pass memory-bound kernel could reach at this moment.
    std::vector<double> sums(static_cast<size_t>(m));
    std::vector<double> rd, rdc;
    for (int r = 0; r < reps; ++r) {
      const Timing tm = time_call([&] {
        pool.parallel_for(m / 64, [&](int64_t task, int) {
          for (int64_t row = task * 64; row < task * 64 + 64; ++row) {
            const float* xr = x.data() + row * d;
            float acc[16] = {0};
            for (int64_t j = 0; j < d; j += 16)
              for (int u = 0; u < 16; ++u) acc[u] += xr[j + u];
            double tot = 0;
            for (float v : acc) tot += v;
            sums[size_t(row)] = tot;
          }
        });
      }, 0.3);
      rd.push_back(double(m) * double(d) * 4 / tm.wall * 1e-9);
      rdc.push_back(double(m) * double(d) * 4 / tm.cpu * 1e-9);
    }
    const Stats st = stats_of(gbs), sc2 = stats_of(gbc), rs = stats_of(rd), rc = stats_of(rdc);
    std::printf("| layer_norm_quantize 8192x1024, GB/s (peak = read-only pass) | %d | %.1f | %.1f | %.1f | %.1f %% | %.1f | %.1f | %.1f %% |\n",
                t, st.min, st.median, rs.median, 100.0 * st.median / rs.median, sc2.median, rc.median,
                100.0 * sc2.median / rc.median);
    std::fflush(stdout);
  }
  return 0;
}
