// ffvo bench: time one weight blob on synthetic frames (T frames of W x H), warm-up runs then
// N timed runs, and report per-frame milliseconds (median, min), the stage split, peak RSS and
// - because the cores of a vehicle or a CI machine are often shared - the register-only peak of
// the instruction family the blob's GEMM layers run on this CPU, measured in the same process,
// on the same threads, right before and after the timed runs (ffvo/runtime/peak.h, the loops
// the bench/ executables use). A peak far below the machine's idle figure says the timings
// were taken on busy cores.
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "args.h"
#include "bench_io.h"
#include "command.h"
#include "ffvo/model/model.h"
#include "ffvo/model/sensitivity.h"
#include "ffvo/model/weights.h"
#include "ffvo/runtime/attention.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/gemm.h"
#include "ffvo/runtime/json.h"
#include "ffvo/runtime/peak.h"
#include "ffvo/runtime/thread_pool.h"

namespace ffvo::cli {
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // Linux: KiB
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec) +
         double(u.ru_stime.tv_sec) + 1e-6 * double(u.ru_stime.tv_usec);
}

struct Summary {
  double min = 0, median = 0;
};

Summary summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  const size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return s;
}

// The peak loop of the instruction family that dominates a blob of this precision: that of the
// kernel its GEMM layers of the precision's weight type run at the active ISA level (a layer's,
// so that an S8 layer's own kernel choice counts: VNNI, AMX, vpmaddubsw or vpmaddwd ...; bf16:
// vdpbf16ps or FMA; f32 / f16: FMA), else that of the type's kernel.
struct PeakChoice {
  const char* name = "none";
  const char* instructions = "";
  bool runs = false;
  PeakKind kind = PeakKind::Sse2F32;
};

// The first backbone layer of weight type t (the layers that hold most of the FLOPs), or null.
const PackedLinear* backbone_layer(const model::ModelWeights& w, WeightType t) {
  for (const std::vector<model::BlockWeights>* blocks : {&w.pi3().encoder, &w.pi3().decoder})
    for (const model::BlockWeights& b : *blocks)
      for (const model::Linear* l : {&b.qkv, &b.proj, &b.fc1, &b.fc2})
        if (!l->w.empty() && l->w.type() == t) return &l->w;
  return nullptr;
}

// The kernel the backbone's t layers run (S8: narrowed layers take another kernel).
const char* backbone_kernel(const model::ModelWeights& w, WeightType t) {
  const PackedLinear* l = backbone_layer(w, t);
  return l ? gemm_kernel_name(*l) : gemm_kernel_name(t);
}

PeakChoice peak_for(const model::ModelWeights& w) {
  const std::string prec = w.precision();
  const WeightType t = prec == "int8" ? WeightType::S8 : prec == "bf16" ? WeightType::BF16
                       : prec == "f16" ? WeightType::F16 : WeightType::F32;
  PeakChoice c;
  const PackedLinear* l = backbone_layer(w, t);
  c.kind = l ? peak_for_gemm(*l) : peak_for_gemm(t);
  c.name = peak_kind_name(c.kind);
  c.instructions = peak_kind_instructions(c.kind);
  c.runs = peak_available(c.kind);  // the machine's capability: the peak describes the cores
  return c;
}

double measure_peak_gops(const PeakChoice& c, int threads) {
  return c.runs ? measure_peak(c.kind, threads) : 0.0;
}

bool all_finite(const std::vector<float>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

int cmd_bench(int argc, char** argv) {
  Args a(
      "ffvo bench MODEL.ffvo [--frames T] [--width W] [--height H] [--warmup N] [--iters N]\n"
      "           [--threads N] [--attention auto|f32|bf16] [--no-peak] [--json]\n"
      "Runs the network on T synthetic frames (smooth moving colour patterns) of W x H: warm-up\n"
      "runs, then timed runs; reports per-frame ms (median, min), the stage split, peak RSS and\n"
      "this CPU's GEMM peak measured in the same process before and after the timed runs.\n"
      "examples:\n"
      "  ffvo bench model_int8.ffvo --frames 8 --threads 2\n"
      "  ffvo bench model_f32.ffvo --width 224 --height 70 --iters 5 --json > bench.json\n"
      "  ffvo bench model_int8.ffvo --input frames.safetensors --dump outputs.safetensors");
  a.option("frames", "1", "T, frames per chunk");
  a.option("width", "518", "frame width (a multiple of the patch size)");
  a.option("height", "154", "frame height (a multiple of the patch size)");
  a.option("warmup", "1", "untimed runs first (the first run sizes the arena)");
  a.option("iters", "3", "timed runs");
  a.option("threads", "0", "worker threads (0: FFVO_THREADS or the affinity count)");
  a.option("attention", "auto",
           "attention precision: auto (f32 for an f32 blob; otherwise bf16 where it is the fast "
           "kernel: AMX tiles, AMD Zen 4/5; else f32), f32, bf16");
  a.option("seed", "1", "seed of the synthetic frames");
  a.option("input", "",
           "frames from this safetensors file (tensor 'frames', (T,3,H,W) in [0,1]) instead of "
           "synthetic ones; sets T, W and H");
  a.option("dump", "", "write the last run's outputs (local_points, conf, poses, pi3_poses) here");
  a.flag("no-peak", "skip the in-process peak measurement");
  a.flag("json", "print one JSON document instead of text");
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().size() != 1) {
    std::fprintf(stderr, "ffvo bench: need exactly one MODEL.ffvo\n%s", a.help_text().c_str());
    return kExitUsage;
  }
  const std::string blob = a.positional()[0];
  BenchFrames in;
  if (a.has("input")) {
    if (a.has("frames") || a.has("width") || a.has("height"))
      throw Error("--input sets the frame count and size: leave out --frames, --width, --height");
    in = read_bench_frames(a.str("input"));
  } else {
    in.t = a.i("frames"), in.width = a.i("width"), in.height = a.i("height");
  }
  const int t = in.t, width = in.width, height = in.height;
  const int warmup = a.i("warmup"), iters = a.i("iters"), threads_opt = a.i("threads");
  const int seed = a.i("seed");
  if (t < 1) throw Error("--frames: must be at least 1, got " + std::to_string(t));
  if (width < 1 || height < 1)
    throw Error("--width / --height: must be positive, got " + std::to_string(width) + "x" +
                std::to_string(height));
  if (warmup < 0) throw Error("--warmup: must be >= 0, got " + std::to_string(warmup));
  if (iters < 1) throw Error("--iters: must be at least 1, got " + std::to_string(iters));
  if (threads_opt < 0) throw Error("--threads: must be >= 0, got " + std::to_string(threads_opt));
  if (seed < 0) throw Error("--seed: must be >= 0, got " + std::to_string(seed));
  const std::string attn = a.str("attention");
  if (attn != "auto" && attn != "f32" && attn != "bf16")
    throw Error("--attention: '" + attn + "' is not one of auto, f32, bf16");

  model::ModelOptions mo;
  mo.threads = threads_opt;
  mo.attention = attn;
  const double load0 = now_s();
  model::Model net(blob, mo);  // throws naming the blob for a missing / corrupt / wrong file
  const double load_s = now_s() - load0;
  const double rss_loaded = peak_rss_mib();
  const int threads = threads_opt > 0 ? threads_opt : ThreadPool::global().n_threads();
  const std::string precision = net.weights().precision();

  if (in.chw.empty()) in.chw = model::synthetic_frames(t, height, width, uint32_t(seed)).frames;
  bool finite = true;
  for (int i = 0; i < warmup; ++i) {
    model::ChunkOutput out = net.run(in.chw.data(), t, height, width);
    finite = finite && all_finite(out.local_points) && all_finite(out.conf);
  }

  const PeakChoice pk = a.has("no-peak") ? PeakChoice{} : peak_for(net.weights());
  const double peak_before = measure_peak_gops(pk, threads);
  std::vector<double> chunk_s, enc_s, dec_s, heads_s, pose_s;
  double cpu_total = 0;
  for (int i = 0; i < iters; ++i) {
    model::StageTimes st;
    model::RunOptions ro;
    ro.times = &st;
    const double c0 = cpu_seconds(), w0 = now_s();
    model::ChunkOutput out = net.run(in.chw.data(), t, height, width, ro);
    chunk_s.push_back(now_s() - w0);
    cpu_total += cpu_seconds() - c0;
    enc_s.push_back(st.encoder);
    dec_s.push_back(st.decoder);
    heads_s.push_back(st.heads);
    pose_s.push_back(st.pose_decoder);
    finite = finite && all_finite(out.local_points) && all_finite(out.conf);
    for (const model::Pose& p : out.poses)
      for (float v : p) finite = finite && std::isfinite(v);
    if (i + 1 == iters && a.has("dump")) write_bench_outputs(a.str("dump"), out);
  }
  const double peak_after = measure_peak_gops(pk, threads);
  if (!finite)
    throw Error(blob + ": the network produced non-finite outputs on the synthetic frames");

  const Summary chunk = summarize(chunk_s);
  const double per_frame_median_ms = 1e3 * chunk.median / t, per_frame_min_ms = 1e3 * chunk.min / t;
  struct stat fst{};
  const double blob_mib = ::stat(blob.c_str(), &fst) == 0 ? double(fst.st_size) / (1 << 20) : 0;
  const model::WeightSummary& ws = net.weights().summary();
  const char* attn_name = net.attention_precision() == AttnPrecision::BF16 ? "bf16" : "f32";

  if (a.has("json")) {
    Json j = Json::object();
    j["blob"] = blob;
    j["blob_mib"] = blob_mib;
    j["precision"] = precision;
    j["attention"] = attn_name;
    j["isa"] = isa_name(active_isa());
    j["gemm_kernel_s8"] = backbone_kernel(net.weights(), WeightType::S8);
    j["narrowed_s8_layers"] = ws.narrowed_s8;
    j["gemm_kernel_f32"] = gemm_kernel_name(WeightType::F32);
    j["attention_kernel"] = attention_kernel_name(net.attention_precision());
    Json layers = Json::object();
    layers["f32"] = ws.n_linear[int(WeightType::F32)];
    layers["bf16"] = ws.n_linear[int(WeightType::BF16)];
    layers["f16"] = ws.n_linear[int(WeightType::F16)];
    layers["s8"] = ws.n_linear[int(WeightType::S8)];
    j["gemm_layers"] = layers;
    j["input"] = a.has("input") ? a.str("input") : std::string("synthetic");
    j["frames"] = t;
    j["width"] = width;
    j["height"] = height;
    j["threads"] = threads;
    j["warmup"] = warmup;
    j["iters"] = iters;
    j["load_s"] = load_s;
    j["per_frame_ms_median"] = per_frame_median_ms;
    j["per_frame_ms_min"] = per_frame_min_ms;
    j["chunk_ms_median"] = 1e3 * chunk.median;
    j["chunk_ms_min"] = 1e3 * chunk.min;
    Json runs = Json::array();
    for (double s : chunk_s) runs.push_back(1e3 * s);
    j["chunk_ms_runs"] = runs;
    j["cpu_s_per_chunk"] = cpu_total / iters;
    Json stages = Json::object();
    stages["encoder"] = 1e3 * summarize(enc_s).median;
    stages["decoder"] = 1e3 * summarize(dec_s).median;
    stages["heads"] = 1e3 * summarize(heads_s).median;
    stages["pose_decoder"] = 1e3 * summarize(pose_s).median;
    j["stage_ms_median"] = stages;
    j["rss_after_load_mib"] = rss_loaded;
    j["peak_rss_mib"] = peak_rss_mib();
    j["arena_high_water_mib"] = double(net.arena_high_water()) / (1 << 20);
    Json peak = Json::object();
    peak["kind"] = pk.name;
    if (pk.runs) {
      peak["instructions"] = pk.instructions;
      peak["gops_before"] = peak_before;
      peak["gops_after"] = peak_after;
      peak["gops"] = 0.5 * (peak_before + peak_after);
    } else {
      peak["gops"] = nullptr;  // --no-peak, or the CPU lacks the ISA of the loop
    }
    peak["threads"] = threads;
    j["gemm_peak"] = peak;
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }

  std::printf("blob:       %s (%.1f MiB, precision %s; GEMM layers %zu f32, %zu bf16, %zu f16, %zu s8)\n",
              blob.c_str(), blob_mib, precision.c_str(), ws.n_linear[int(WeightType::F32)],
              ws.n_linear[int(WeightType::BF16)], ws.n_linear[int(WeightType::F16)],
              ws.n_linear[int(WeightType::S8)]);
  std::printf("kernels:    isa %s, s8 GEMM %s, attention %s (%s)\n", isa_name(active_isa()),
              backbone_kernel(net.weights(), WeightType::S8), attention_kernel_name(net.attention_precision()),
              attn_name);
  std::printf("input:      %d frames of %dx%d (%s), %d threads, %d warm-up + %d timed runs\n", t,
              width, height, a.has("input") ? a.str("input").c_str() : "synthetic", threads, warmup,
              iters);
  std::printf("per frame:  %s ms median, %s ms min (chunk %s ms median; %s CPU-s per chunk)\n",
              fixed(per_frame_median_ms, 2).c_str(), fixed(per_frame_min_ms, 2).c_str(),
              fixed(1e3 * chunk.median, 1).c_str(), fixed(cpu_total / iters, 2).c_str());
  std::printf("stages:     encoder %s, decoder %s, heads %s, pose decoder %s ms (medians)\n",
              fixed(1e3 * summarize(enc_s).median, 1).c_str(),
              fixed(1e3 * summarize(dec_s).median, 1).c_str(),
              fixed(1e3 * summarize(heads_s).median, 1).c_str(),
              fixed(1e3 * summarize(pose_s).median, 1).c_str());
  std::printf("memory:     peak RSS %.1f MiB (%.1f after load), arena high-water %.1f MiB; load %.3f s\n",
              peak_rss_mib(), rss_loaded, double(net.arena_high_water()) / (1 << 20), load_s);
  if (pk.runs)
    std::printf("GEMM peak:  %s (%s) %.0f GOP/s on %d threads (before %.0f, after %.0f)\n",
                pk.name, pk.instructions, 0.5 * (peak_before + peak_after), threads, peak_before,
                peak_after);
  else
    std::printf("GEMM peak:  not measured (%s)\n",
                a.has("no-peak") ? "--no-peak" : "this CPU lacks the peak loop's ISA");
  return kExitOk;
}

}  // namespace

FFVO_COMMAND(bench, "time a .ffvo blob on synthetic frames (per-frame ms, peak RSS, GEMM peak)",
             cmd_bench);

}  // namespace ffvo::cli
