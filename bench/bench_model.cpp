// Model benchmark: per-chunk and per-frame time and peak RSS of one blob on T synthetic frames.
//   bench_model --blob MODEL.ffvo --frames 8 [--size 518x154] [--threads N] [--repeat 1]
// One (blob, T) per process, so the reported peak RSS belongs to that configuration alone.
// The cores are shared (spec/runtime.md 0.8/0.12): the register-only peak loop of the
// instruction family the blob's GEMM layers run on this CPU (ffvo/runtime/peak.h: e.g. VNNI,
// AMX or vpmaddubsw for int8, vdpbf16ps or FMA for bf16, FMA for f32) runs right before and
// after the timed chunk on the same threads, and the result is also given as % of that peak.
// FLOPs follow spec/pi3.md 10 (2 x multiply-adds of every GEMM and attention product).
#include <sys/resource.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "ffvo/model/model.h"
#include "ffvo/model/sensitivity.h"
#include "ffvo/model/weights.h"
#include "ffvo/runtime/process_stats.h"
#include "ffvo/runtime/attention.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/gemm.h"
#include "ffvo/runtime/thread_pool.h"
#include "peak.h"

using namespace ffvo;
using namespace ffvo::model;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec) +
         double(u.ru_stime.tv_sec) + 1e-6 * double(u.ru_stime.tv_usec);
}


// GEMM + attention FLOPs of one block over n tokens in sequences of len tokens.
double block_flops(double n, double len, double d, double mlp) {
  return n * 2.0 * (4.0 * d * d + 2.0 * d * mlp) + 4.0 * n * len * d;
}

struct Flops {
  double per_frame_independent = 0, global_attention = 0;
  double total() const { return per_frame_independent + global_attention; }
};

Flops count_flops(const ModelConfig& c, bool camera, int t, int height, int width) {
  const Pi3Config& p = c.pi3;
  const double P = double(height / p.patch_size) * (width / p.patch_size);
  const double se = 1 + p.enc_registers + P, s = p.dec_registers + P, T = t;
  Flops f;
  double frame = 2.0 * P * p.patch_dim() * p.enc_dim;
  frame += p.enc_depth * block_flops(se, se, p.enc_dim, p.enc_mlp_dim);
  for (int i = 0; i < p.dec_depth; ++i) {
    if (i % 2 == 0) frame += block_flops(s, s, p.dec_dim, p.dec_mlp_dim);
    else frame += block_flops(s, 0, p.dec_dim, p.dec_mlp_dim);
  }
  const int heads = camera ? 3 : 2;
  for (int h = 0; h < heads; ++h) {
    const double cout = h < 2 ? p.head_dim : p.cam_dim;
    frame += 2.0 * s * 2 * p.dec_dim * p.head_dim + 2.0 * P * p.head_dim * cout;
    frame += p.head_depth * block_flops(s, s, p.head_dim, p.head_mlp_dim);
  }
  frame += 2.0 * P * p.head_dim * (3.0 + 1.0) * p.patch_size * p.patch_size;
  if (camera) frame += 2.0 * P * 6 * p.cam_dim * p.cam_dim;
  f.global_attention = (p.dec_depth / 2) * 4.0 * (T * s) * (T * s) * p.dec_dim;
  if (c.has_pose_decoder) {
    const PoseDecoderConfig& d = c.pd;
    const double m = d.cam_tokens(), l = s + m;
    frame += 2.0 * s * d.in_dim * d.dim;
    frame += (d.stages() + d.frame_blocks) * block_flops(l, l, d.dim, d.mlp_dim);
    for (int st = 0; st < d.stages(); ++st) {
      const double keys = (st < d.local_stages ? std::min(T, 2.0 * d.window + 1) : T) * l;
      frame += 2.0 * m * d.dim * d.dim * 2 + 2.0 * l * d.dim * 2 * d.dim + 4.0 * m * keys * d.dim +
               2.0 * m * d.dim * d.mlp_dim * 2;
    }
  }
  f.per_frame_independent = frame * T;
  return f;
}

// The weight type of a blob's precision, and the peak of the kernel its GEMM layers of that type
// run (a layer, so that an S8 layer's own kernel choice counts), else of the type's kernel.
WeightType precision_weight_type(const std::string& prec) {
  return prec == "int8" ? WeightType::S8 : prec == "bf16" ? WeightType::BF16
         : prec == "f16" ? WeightType::F16 : WeightType::F32;
}

ffvo_bench::PeakKind model_peak(const ModelWeights& w) {
  const WeightType t = precision_weight_type(w.precision());
  for (const std::vector<BlockWeights>* blocks : {&w.pi3().encoder, &w.pi3().decoder})
    for (const BlockWeights& b : *blocks)
      for (const Linear* l : {&b.qkv, &b.proj, &b.fc1, &b.fc2})
        if (!l->w.empty() && l->w.type() == t) return ffvo_bench::peak_for_gemm(l->w);
  return ffvo_bench::peak_for_gemm(t);
}

const char* arg(int argc, char** argv, const char* name, const char* def) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return def;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    // --peak-only KIND: just the register-only peak loop (to bracket another program's run,
    // e.g. the PyTorch reference, on the same cores). KIND: a peak loop's name
    // (ffvo::peak_kind_name, e.g. avx2_fma_f32), or vnni / int8, bf16, fma32 / f32: the loop of
    // this CPU's kernel for that precision.
    const std::string peak_only = arg(argc, argv, "--peak-only", "");
    if (!peak_only.empty()) {
      const int th = std::atoi(arg(argc, argv, "--threads", "2"));
      ffvo_bench::PeakKind k;
      if (!ffvo::parse_peak_kind(peak_only.c_str(), &k))
        k = ffvo_bench::peak_for_gemm(peak_only == "vnni" || peak_only == "int8" ? WeightType::S8
                                      : peak_only == "bf16"                      ? WeightType::BF16
                                                                                 : WeightType::F32);
      std::printf("in_process_peak_%s_gops=%.0f threads=%d kind=%s\n", peak_only.c_str(),
                  ffvo_bench::measure_peak(k, th, 1.0), th, ffvo_bench::peak_kind_name(k));
      return 0;
    }
    const std::string blob = arg(argc, argv, "--blob", "");
    if (blob.empty()) {
      std::fprintf(stderr,
                   "usage: bench_model --blob MODEL.ffvo [--frames T] [--size WxH] [--threads N]\n"
                   "                   [--repeat R] [--attention auto|f32|bf16]\n");
      return 2;
    }
    const int t = std::atoi(arg(argc, argv, "--frames", "1"));
    const int repeat = std::atoi(arg(argc, argv, "--repeat", "1"));
    int width = 0, height = 0;
    if (std::sscanf(arg(argc, argv, "--size", "518x154"), "%dx%d", &width, &height) != 2)
      throw Error("--size: expected WxH");
    ModelOptions mo;
    mo.threads = std::atoi(arg(argc, argv, "--threads", "0"));
    mo.attention = arg(argc, argv, "--attention", "auto");

    const double t_load0 = now_s();
    Model net(blob, mo);
    const double load_s = now_s() - t_load0;
    const double rss_loaded = ffvo::peak_rss_mib();
    SensitivityInput in = synthetic_frames(t, height, width);
    Flops fl = count_flops(net.config(), net.has_pi3_camera(), t, height, width);
    const WeightSummary& ws = net.weights().summary();
    const double wmib = double(ws.linear_bytes[0] + ws.linear_bytes[1] + ws.linear_bytes[2] +
                               ws.linear_bytes[3]) / (1 << 20);
    struct stat st{};
    ::stat(blob.c_str(), &st);
    std::printf("# blob %s (%.0f MiB on disk, GEMM weights %.0f MiB: %zu f32 %zu bf16 %zu f16 "
                "%zu s8 layers, %zu zero-copy), precision %s, attention %s, isa %s, kernels %s / %s\n",
                blob.c_str(), double(st.st_size) / (1 << 20), wmib, ws.n_linear[int(WeightType::F32)],
                ws.n_linear[int(WeightType::BF16)], ws.n_linear[int(WeightType::F16)],
                ws.n_linear[int(WeightType::S8)], ws.packed_views, net.weights().precision().c_str(),
                attention_precision_name(net.attention_precision()),
                isa_name(active_isa()), gemm_kernel_name(WeightType::S8),
                attention_kernel_name(net.attention_precision()));
    const ffvo_bench::PeakKind pk = model_peak(net.weights());
    const int threads = mo.threads > 0 ? mo.threads : ThreadPool::global().n_threads();
    const bool have_peak = ffvo_bench::peak_available(pk);
    const double peak_before = have_peak ? ffvo_bench::measure_peak(pk, threads) : 0;
    double best = 1e30, best_cpu = 0;
    StageTimes bt;
    for (int r = 0; r < std::max(1, repeat); ++r) {
      StageTimes times;
      RunOptions ro;
      ro.times = &times;
      const double c0 = cpu_seconds();
      ChunkOutput out = net.run(in.frames.data(), t, height, width, ro);
      const double cpu = cpu_seconds() - c0;
      if (times.total < best) {
        best = times.total;
        best_cpu = cpu;
        bt = times;
      }
      if (out.local_points.empty()) throw Error("no output");
    }
    const double peak_after = have_peak ? ffvo_bench::measure_peak(pk, threads) : 0;
    const double peak = 0.5 * (peak_before + peak_after);
    const char* pk_name = ffvo_bench::peak_kind_name(pk);
    std::printf("T=%d size=%dx%d threads=%d load_s=%.2f chunk_s=%.2f per_frame_s=%.3f cpu_s=%.1f "
                "encoder_s=%.2f decoder_s=%.2f heads_s=%.2f pose_s=%.2f tflop=%.2f "
                "(global-attn %.2f) gflops=%.0f rss_after_load_mib=%.0f peak_rss_mib=%.0f "
                "arena_mib=%.0f in_process_peak_%s_gops=%.0f (before %.0f after %.0f) pct_of_peak=%.1f\n",
                t, width, height, threads, load_s, best, best / t, best_cpu, bt.encoder, bt.decoder,
                bt.heads, bt.pose_decoder, fl.total() / 1e12, fl.global_attention / 1e12,
                fl.total() / best / 1e9, rss_loaded, ffvo::peak_rss_mib(),
                double(net.arena_high_water()) / (1 << 20), pk_name, peak, peak_before,
                peak_after, peak > 0 ? 100.0 * fl.total() / best / 1e9 / peak : 0.0);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_model: %s\n", e.what());
    return 1;
  }
}
