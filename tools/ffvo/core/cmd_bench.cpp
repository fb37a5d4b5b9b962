// ffvo bench: time one weight blob on synthetic frames (T frames of W x H), warm-up runs then
// N timed runs, and report per-frame milliseconds (median, min), the stage split, peak RSS and
// - because the cores of a vehicle or a CI machine are often shared - the register-only peak of
// the instruction family the blob's GEMM layers run on this CPU, measured in the same process,
// on the same threads, right before and after the timed runs (ffvo/runtime/peak.h, the loops
// the bench/ executables use). A peak far below the machine's idle figure says the timings
// were taken on busy cores.
//
// --roofline (issue 15 §1): one more run after the timed ones with the runtime's op counters on
// (ffvo/runtime/op_counters.h), and per part of the network (encoder, decoder frame / global
// blocks, heads, pose decoder, other) its counted GEMM and attention FLOPs and bytes, the lower
// bound on its time from the peaks of the instruction families its kernels ran and the memory
// read bandwidth, all measured in this process, the measured time and measured / bound.
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "args.h"
#include "bench_io.h"
#include "command.h"
#include "ffvo/model/model.h"
#include "ffvo/model/sensitivity.h"
#include "ffvo/model/weights.h"
#include "ffvo/runtime/process_stats.h"
#include "ffvo/runtime/attention.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/gemm.h"
#include "ffvo/runtime/json.h"
#include "ffvo/runtime/op_counters.h"
#include "ffvo/runtime/peak.h"
#include "ffvo/runtime/thread_pool.h"
#include "run_settings.h"

namespace ffvo::cli {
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

// --roofline: the counted run, the peaks its kernels need, the bandwidth, and one row per part.
struct RooflineRow {
  std::string part;
  double gemm_gflop = 0, attn_gflop = 0, mb = 0;
  double compute_ms = 0, memory_ms = 0, bound_ms = 0, measured_ms = 0;
  uint64_t gemm_calls = 0, attn_calls = 0;
  bool bound_ok = false;  // every peak it needs was measured (> 0)
  double ratio() const { return bound_ok && bound_ms > 0 ? measured_ms / bound_ms : NAN; }
  // The fraction of the roofline reached: the bounding resource's achieved rate over its peak.
  double pct_of_peak() const {
    return bound_ok && bound_ms > 0 && measured_ms > 0 ? 100.0 * bound_ms / measured_ms : NAN;
  }
  const char* bound_by() const {
    if (!bound_ok || bound_ms <= 0) return "-";
    return compute_ms >= memory_ms ? "compute" : "memory";
  }
};

struct Roofline {
  std::string cpu;
  int threads = 0;
  double bandwidth_gbs = 0;
  std::vector<std::pair<PeakKind, double>> peaks;  // G(FL)OP/s of every family the run used
  std::vector<std::pair<PeakKind, uint64_t>> gemm_flops, attn_flops;  // per family, all parts
  std::vector<RooflineRow> rows;  // the parts, then "total"
};

// The order of the report; "other" (outside every scope) last.
constexpr OpPart kRooflineParts[] = {OpPart::Encoder, OpPart::DecoderFrame, OpPart::DecoderGlobal,
                                     OpPart::Heads, OpPart::PoseDecoder, OpPart::Other};

Roofline measure_roofline(model::Model& net, const BenchFrames& in, int threads,
                          const PeakChoice& gemm_pk, double gemm_peak_gops) {
  Roofline r;
  r.cpu = cpu_features().brand.empty() ? std::string("unknown CPU") : cpu_features().brand;
  r.threads = threads;
  set_op_counting(true);
  reset_op_counters();
  double wall = 0;
  try {
    const double w0 = now_s();
    net.run(in.chw.data(), in.t, in.height, in.width);
    wall = now_s() - w0;
  } catch (...) {
    set_op_counting(false);
    throw;
  }
  set_op_counting(false);
  OpPartCounts counts[kOpPartCount];
  for (int p = 0; p < kOpPartCount; ++p) counts[p] = op_counters(OpPart(p));

  // The peak of every instruction family that ran FLOPs; the timed runs' GEMM peak is reused.
  uint64_t by_kind_gemm[kPeakKindCount] = {}, by_kind_attn[kPeakKindCount] = {};
  for (const OpPartCounts& c : counts)
    for (int k = 0; k < kPeakKindCount; ++k) {
      by_kind_gemm[k] += c.gemm_flops_by_peak[k];
      by_kind_attn[k] += c.attn_flops_by_peak[k];
    }
  double peak[kPeakKindCount] = {};
  for (int k = 0; k < kPeakKindCount; ++k) {
    if (by_kind_gemm[k] == 0 && by_kind_attn[k] == 0) continue;
    const PeakKind kind = PeakKind(k);
    if (gemm_pk.runs && kind == gemm_pk.kind && gemm_peak_gops > 0)
      peak[k] = gemm_peak_gops;
    else
      peak[k] = peak_available(kind) ? measure_peak(kind, threads) : 0.0;
    r.peaks.push_back({kind, peak[k]});
    if (by_kind_gemm[k]) r.gemm_flops.push_back({kind, by_kind_gemm[k]});
    if (by_kind_attn[k]) r.attn_flops.push_back({kind, by_kind_attn[k]});
  }
  r.bandwidth_gbs = measure_read_bandwidth_gbs(threads);

  auto make_row = [&](const std::string& name, const OpPartCounts& c) {
    RooflineRow row;
    row.part = name;
    row.gemm_gflop = 1e-9 * double(c.gemm_flops);
    row.attn_gflop = 1e-9 * double(c.attn_flops);
    const double bytes = double(c.gemm_bytes) + double(c.attn_bytes);
    row.mb = 1e-6 * bytes;
    row.gemm_calls = c.gemm_calls;
    row.attn_calls = c.attn_calls;
    row.bound_ok = r.bandwidth_gbs > 0;
    double compute_s = 0;
    for (int k = 0; k < kPeakKindCount; ++k) {
      const double f = double(c.gemm_flops_by_peak[k]) + double(c.attn_flops_by_peak[k]);
      if (f == 0) continue;
      if (peak[k] > 0) compute_s += f / (peak[k] * 1e9);
      else row.bound_ok = false;
    }
    row.compute_ms = 1e3 * compute_s;
    row.memory_ms = r.bandwidth_gbs > 0 ? 1e3 * bytes / (r.bandwidth_gbs * 1e9) : 0;
    row.bound_ms = std::max(row.compute_ms, row.memory_ms);
    return row;
  };
  double parts_s = 0;
  OpPartCounts total;
  for (OpPart p : kRooflineParts) {
    const OpPartCounts& c = counts[int(p)];
    RooflineRow row = make_row(op_part_name(p), c);
    if (p == OpPart::Other) {
      row.measured_ms = 1e3 * std::max(0.0, wall - parts_s);  // the rest of the forward
    } else {
      row.measured_ms = 1e3 * c.seconds;
      parts_s += c.seconds;
    }
    r.rows.push_back(row);
    total.gemm_flops += c.gemm_flops;
    total.gemm_bytes += c.gemm_bytes;
    total.gemm_calls += c.gemm_calls;
    total.attn_flops += c.attn_flops;
    total.attn_bytes += c.attn_bytes;
    total.attn_calls += c.attn_calls;
  }
  // The total's bound is the sum of the parts' bounds (each part is bounded on its own).
  RooflineRow tot = make_row("total", total);
  tot.compute_ms = tot.memory_ms = tot.bound_ms = 0;
  for (const RooflineRow& row : r.rows) {
    tot.compute_ms += row.compute_ms;
    tot.memory_ms += row.memory_ms;
    tot.bound_ms += row.bound_ms;
    tot.bound_ok = tot.bound_ok && (row.bound_ok || row.bound_ms == 0);
  }
  tot.measured_ms = 1e3 * wall;
  r.rows.push_back(tot);
  return r;
}

Json finite_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json roofline_json(const Roofline& r) {
  Json j = Json::object();
  j["cpu"] = r.cpu;
  j["threads"] = r.threads;
  j["read_bandwidth_gbs"] = finite_or_null(r.bandwidth_gbs);
  Json peaks = Json::object();
  for (const auto& [kind, gops] : r.peaks) {
    Json p = Json::object();
    p["instructions"] = peak_kind_instructions(kind);
    p["gops"] = gops > 0 ? Json(gops) : Json(nullptr);
    uint64_t g = 0, at = 0;
    for (const auto& [k, f] : r.gemm_flops) if (k == kind) g = f;
    for (const auto& [k, f] : r.attn_flops) if (k == kind) at = f;
    p["gemm_gflop"] = 1e-9 * double(g);
    p["attention_gflop"] = 1e-9 * double(at);
    peaks[peak_kind_name(kind)] = p;
  }
  j["peaks"] = peaks;
  auto row_json = [](const RooflineRow& row) {
    Json o = Json::object();
    o["gemm_gflop"] = row.gemm_gflop;
    o["attention_gflop"] = row.attn_gflop;
    o["mb"] = row.mb;
    o["gemm_calls"] = row.gemm_calls;
    o["attention_calls"] = row.attn_calls;
    o["compute_ms"] = row.compute_ms;
    o["memory_ms"] = row.memory_ms;
    o["bound_ms"] = row.bound_ok ? Json(row.bound_ms) : Json(nullptr);
    o["measured_ms"] = row.measured_ms;
    o["ratio"] = finite_or_null(row.ratio());
    o["pct_of_peak"] = finite_or_null(row.pct_of_peak());
    o["bound_by"] = row.bound_by();
    return o;
  };
  Json parts = Json::object();
  for (size_t i = 0; i + 1 < r.rows.size(); ++i) parts[r.rows[i].part] = row_json(r.rows[i]);
  j["parts"] = parts;
  j["total"] = row_json(r.rows.back());
  return j;
}

std::string cell(double v, int digits, int width) {
  char b[64];
  if (std::isfinite(v)) std::snprintf(b, sizeof b, "%*.*f", width, digits, v);
  else std::snprintf(b, sizeof b, "%*s", width, "-");
  return b;
}

void print_roofline(const Roofline& r) {
  std::printf("roofline:   %s, %d threads; memory read bandwidth %.1f GB/s\n", r.cpu.c_str(),
              r.threads, r.bandwidth_gbs);
  for (const auto& [kind, gops] : r.peaks) {
    uint64_t g = 0, at = 0;
    for (const auto& [k, f] : r.gemm_flops) if (k == kind) g = f;
    for (const auto& [k, f] : r.attn_flops) if (k == kind) at = f;
    std::printf("  peak %-13s %-50s %6.1f G/s (%s GFLOP GEMM, %s GFLOP attention)\n",
                peak_kind_name(kind), peak_kind_instructions(kind), gops,
                fixed(1e-9 * double(g), 3).c_str(), fixed(1e-9 * double(at), 3).c_str());
  }
  std::printf("  %-15s %10s %10s %9s %9s %11s %7s %7s  %s\n", "part", "GEMM GFLOP", "attn GFLOP",
              "MB", "bound ms", "measured ms", "ratio", "% peak", "bound by");
  for (const RooflineRow& row : r.rows) {
    std::printf("  %-15s %s %s %s %s %s %s %s  %s\n", row.part.c_str(),
                cell(row.gemm_gflop, 3, 10).c_str(), cell(row.attn_gflop, 3, 10).c_str(),
                cell(row.mb, 1, 9).c_str(), cell(row.bound_ok ? row.bound_ms : NAN, 2, 9).c_str(),
                cell(row.measured_ms, 2, 11).c_str(), cell(row.ratio(), 2, 7).c_str(),
                cell(row.pct_of_peak(), 1, 7).c_str(), row.bound_by());
  }
  std::printf("  bound = max(sum of FLOPs / peak of the kernel family that ran them, bytes / bandwidth),\n"
              "  total bound = sum of the parts' bounds; ratio = measured / bound; %% peak = 100 * bound /\n"
              "  measured; other = the rest of the forward (outside the parts' scopes)\n");
}

int cmd_bench(int argc, char** argv) {
  Args a(
      "ffvo bench MODEL.ffvo [--frames T] [--width W] [--height H] [--warmup N] [--iters N]\n"
      "           [--threads N] [--attention auto|f32|bf16|int8] [--no-peak] [--roofline] [--json]\n"
      "Runs the network on T synthetic frames (smooth moving colour patterns) of W x H: warm-up\n"
      "runs, then timed runs; reports per-frame ms (median, min), the stage split, peak RSS and\n"
      "this CPU's GEMM peak measured in the same process before and after the timed runs.\n"
      "--roofline adds one counted run: per part of the network its FLOPs and bytes, the lower\n"
      "bound on its time from this CPU's measured peaks and memory bandwidth, and measured / bound.\n"
      "examples:\n"
      "  ffvo bench model_int8.ffvo --frames 8 --threads 2\n"
      "  ffvo bench model_f32.ffvo --width 224 --height 70 --iters 5 --json > bench.json\n"
      "  ffvo bench model_int8.ffvo --frames 8 --width 224 --height 70 --roofline\n"
      "  ffvo bench model_int8.ffvo --input frames.safetensors --dump outputs.safetensors");
  a.option("frames", "1", "T, frames per chunk");
  a.option("width", "", "frame width, a multiple of the patch size (default: the model's native width, else 518)");
  a.option("height", "", "frame height, a multiple of the patch size (default: the width at 518:154, KITTI's aspect)");
  a.option("warmup", "1", "untimed runs first (the first run sizes the arena)");
  a.option("iters", "3", "timed runs");
  a.option("threads", "0", "worker threads (0: FFVO_THREADS or the affinity count)");
  a.option("attention", "auto",
           "attention precision: auto (f32 for an f32 blob; otherwise bf16 where it is the fast "
           "kernel: AMX tiles, AMD Zen 4/5; else f32), f32, bf16, int8 (q.k^T in int8: vpdpbusd "
           "on AVX512-VNNI, with p.v in bf16 where AVX512-BF16; an emulation elsewhere)");
  a.option("seed", "1", "seed of the synthetic frames");
  a.option("input", "",
           "frames from this safetensors file (tensor 'frames', (T,3,H,W) in [0,1]) instead of "
           "synthetic ones; sets T, W and H");
  a.option("dump", "", "write the last run's outputs (local_points, conf, poses, pi3_poses) here");
  a.flag("no-peak", "skip the in-process peak measurement");
  a.flag("roofline",
         "one more run with op counters: per part FLOPs, bytes, the bound from this CPU's peaks "
         "and memory bandwidth, measured time and measured / bound (needs the peaks: not with "
         "--no-peak)");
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
    in.t = a.i("frames");
    in.width = a.has("width") ? a.i("width") : 0;  // 0: chosen once the model is open
    in.height = a.has("height") ? a.i("height") : 0;
  }
  const int t = in.t;
  const int warmup = a.i("warmup"), iters = a.i("iters"), threads_opt = a.i("threads");
  const int seed = a.i("seed");
  if (t < 1) throw Error("--frames: must be at least 1, got " + std::to_string(t));
  if ((a.has("width") && in.width < 1) || (a.has("height") && in.height < 1))
    throw Error("--width / --height: must be positive, got " + a.str("width") + "x" + a.str("height"));
  if (warmup < 0) throw Error("--warmup: must be >= 0, got " + std::to_string(warmup));
  if (iters < 1) throw Error("--iters: must be at least 1, got " + std::to_string(iters));
  if (threads_opt < 0) throw Error("--threads: must be >= 0, got " + std::to_string(threads_opt));
  if (seed < 0) throw Error("--seed: must be >= 0, got " + std::to_string(seed));
  if (a.has("roofline") && a.has("no-peak"))
    throw Error("--roofline needs the in-process peak measurements: leave out --no-peak");
  const std::string attn = a.str("attention");
  if (!model::is_attention_option(attn))
    throw Error("--attention: '" + attn + "' is not one of " + model::attention_options(", "));

  model::ModelOptions mo;
  mo.threads = threads_opt;
  mo.attention = attn;
  const double load0 = now_s();
  model::Model net(blob, mo);  // throws naming the blob for a missing / corrupt / wrong file
  const double load_s = now_s() - load0;
  const double rss_loaded = peak_rss_mib();
  const int threads = threads_opt > 0 ? threads_opt : ThreadPool::global().n_threads();
  const std::string precision = net.weights().precision();
  if (in.width == 0 || in.height == 0) {
    // The model's native width (blob metadata) unless --width; the height at KITTI's aspect
    // (518 x 154), rounded to the patch, unless --height.
    const model::RunDefaults md = model::read_run_defaults(net.weights().blob());
    const int patch = net.config().pi3.patch_size;
    std::string from = "--width";
    if (in.width == 0) {
      in.width = md.input_width ? *md.input_width : kBuiltinWidth;
      from = md.input_width ? "from the model" : "built-in default; the model names none";
    }
    if (in.height == 0) in.height = std::max(patch, int(std::lround(in.width * 154.0 / 518.0 / patch)) * patch);
    if (!a.has("json"))
      std::printf("frames: width %d (%s), height %d (%s)\n", in.width, from.c_str(), in.height,
                  a.has("height") ? "--height" : "518:154 aspect");
  }
  const int width = in.width, height = in.height;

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
  const bool roofline = a.has("roofline");
  const Roofline rf = roofline ? measure_roofline(net, in, threads, pk, 0.5 * (peak_before + peak_after))
                               : Roofline{};

  const Summary chunk = summarize(chunk_s);
  const double per_frame_median_ms = 1e3 * chunk.median / t, per_frame_min_ms = 1e3 * chunk.min / t;
  struct stat fst{};
  const double blob_mib = ::stat(blob.c_str(), &fst) == 0 ? double(fst.st_size) / (1 << 20) : 0;
  const model::WeightSummary& ws = net.weights().summary();
  const char* attn_name = attention_precision_name(net.attention_precision());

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
    if (roofline) j["roofline"] = roofline_json(rf);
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
  if (roofline) print_roofline(rf);
  return kExitOk;
}

}  // namespace

FFVO_COMMAND(bench, "time a .ffvo blob on synthetic frames (per-frame ms, peak RSS, GEMM peak)",
             cmd_bench);

}  // namespace ffvo::cli
