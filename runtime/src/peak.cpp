// The peak-loop dispatcher (ffvo/runtime/peak.h), generic code: availability from the detected
// CPU, the per-ISA loops (runtime/kernels/peak_*.cpp) called only where they can run, the
// multi-threaded measurement, and the kernel-name -> instruction-family map. The x86-64
// baseline loop (mulps / addps on xmm, SSE2) is here, as it needs no ISA flags.
#include "ffvo/runtime/peak.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include "ffvo/runtime/cpu.h"

namespace ffvo {

// The loops: each runs `iters` iterations and returns the instructions the peak counts.
namespace peak_detail {
#if defined(__x86_64__)
int64_t peak_loop_avx2_fma32(int64_t iters);      // peak_avx2.cpp
int64_t peak_loop_avx2_u8s8(int64_t iters);
int64_t peak_loop_avx2_s16(int64_t iters);
int64_t peak_loop_avx512_fma32(int64_t iters);    // peak_avx512.cpp
int64_t peak_loop_avx512_s16(int64_t iters);
int64_t peak_loop_avx512_vnni(int64_t iters);     // peak_vnni.cpp
int64_t peak_loop_avx512_bf16(int64_t iters);     // peak_bf16.cpp
int64_t peak_loop_amx_bf16(int64_t iters);
int64_t peak_loop_amx_int8(int64_t iters);
#endif
#if defined(__aarch64__)
int64_t peak_loop_neon_fma32(int64_t iters);      // peak_neon.cpp
int64_t peak_loop_neon_s8(int64_t iters);
int64_t peak_loop_neon_sdot(int64_t iters);       // peak_neon_dot.cpp
int64_t peak_loop_neon_fp16(int64_t iters);       // peak_neon_fp16.cpp
#endif
}  // namespace peak_detail

namespace {

using namespace peak_detail;

#if defined(__x86_64__)
// 7 mulps chains (times 1.0) and 7 addps chains (plus 1e-3) interleaved on xmm2-15: two
// independent instruction streams, as the generic kernels' separate multiplies and adds.
int64_t peak_loop_sse2_f32(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const uint32_t a_bits = 0x3a83126fu, one_bits = 0x3f800000u;  // 1e-3f, 1.0f
#define FFVO_MA(m, a) "mulps %%xmm1, %%xmm" m "\n\t" "addps %%xmm0, %%xmm" a "\n\t"
  __asm__ volatile(
      "movd %k[a], %%xmm0\n\t"
      "pshufd $0, %%xmm0, %%xmm0\n\t"
      "movd %k[one], %%xmm1\n\t"
      "pshufd $0, %%xmm1, %%xmm1\n\t"
      "movaps %%xmm1, %%xmm2\n\tmovaps %%xmm1, %%xmm3\n\tmovaps %%xmm1, %%xmm4\n\t"
      "movaps %%xmm1, %%xmm5\n\tmovaps %%xmm1, %%xmm6\n\tmovaps %%xmm1, %%xmm7\n\t"
      "movaps %%xmm1, %%xmm8\n\t"
      "xorps %%xmm9, %%xmm9\n\txorps %%xmm10, %%xmm10\n\txorps %%xmm11, %%xmm11\n\t"
      "xorps %%xmm12, %%xmm12\n\txorps %%xmm13, %%xmm13\n\txorps %%xmm14, %%xmm14\n\t"
      "xorps %%xmm15, %%xmm15\n\t"
      "1:\n\t" FFVO_MA("2", "9") FFVO_MA("3", "10") FFVO_MA("4", "11") FFVO_MA("5", "12")
      FFVO_MA("6", "13") FFVO_MA("7", "14") FFVO_MA("8", "15")
      "dec %[n]\n\t"
      "jnz 1b\n\t"
      : [n] "+r"(n)
      : [a] "r"(a_bits), [one] "r"(one_bits)
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10",
        "xmm11", "xmm12", "xmm13", "xmm14", "xmm15", "cc");
#undef FFVO_MA
  return iters * 14;
}
#endif

struct KindInfo {
  const char* name;
  const char* instructions;
  double ops;  // per counted instruction
};

const KindInfo& info(PeakKind k) {
  static const KindInfo kInfo[kPeakKindCount] = {
      {"sse2_f32", "mulps / addps xmm", 4.0},
      {"avx2_fma_f32", "vfmadd231ps ymm", 2.0 * 8},
      {"avx2_u8s8", "vpmaddubsw ymm + vpmaddwd ymm (ones) + vpaddd ymm", 2.0 * 32},
      {"avx2_s16", "vpmaddwd ymm + vpaddd ymm", 2.0 * 16},
      {"avx512_fma_f32", "vfmadd231ps zmm", 2.0 * 16},
      {"avx512_s16", "vpmaddwd zmm + vpaddd zmm", 2.0 * 32},
      {"avx512_vnni_u8s8", "vpdpbusd zmm", 2.0 * 64},
      {"avx512_bf16_dot", "vdpbf16ps zmm", 2.0 * 32},
      {"amx_int8", "tdpbusd (16 x 64-byte tiles)", 2.0 * 16 * 16 * 64},
      {"amx_bf16", "tdpbf16ps (16 x 64-byte tiles)", 2.0 * 16 * 16 * 32},
      {"neon_fma_f32", "fmla v.4s", 2.0 * 4},
      {"neon_s8", "smull v.8h + sadalp v.4s", 2.0 * 8},
      {"neon_sdot", "sdot v.4s", 2.0 * 16},
      {"neon_fp16", "fmla v.8h", 2.0 * 8},
  };
  const int i = int(k);
  return kInfo[i >= 0 && i < kPeakKindCount ? i : 0];
}

bool valid(PeakKind k) { return int(k) >= 0 && int(k) < kPeakKindCount; }

bool contains(const char* s, const char* part) { return std::strstr(s, part) != nullptr; }

PeakKind baseline_kind() {
#if defined(__aarch64__)
  return PeakKind::NeonFma32;
#else
  return PeakKind::Sse2F32;
#endif
}

}  // namespace

const char* peak_kind_name(PeakKind k) { return valid(k) ? info(k).name : "unknown"; }

const char* peak_kind_instructions(PeakKind k) { return valid(k) ? info(k).instructions : "?"; }

double peak_ops_per_instr(PeakKind k) { return valid(k) ? info(k).ops : 0.0; }

bool parse_peak_kind(const char* name, PeakKind* out) {
  if (!name) return false;
  for (int i = 0; i < kPeakKindCount; ++i)
    if (std::strcmp(name, info(PeakKind(i)).name) == 0) {
      *out = PeakKind(i);
      return true;
    }
  return false;
}

bool peak_available(PeakKind k) {
  const Isa isa = detected_isa();
  switch (k) {
#if defined(__x86_64__)
    case PeakKind::Sse2F32: return true;
    case PeakKind::Avx2Fma32:
    case PeakKind::Avx2U8S8:
    case PeakKind::Avx2S16: return isa >= Isa::Avx2;
    case PeakKind::Avx512Fma32:
    case PeakKind::Avx512S16: return isa >= Isa::Avx512;
    case PeakKind::Avx512Vnni: return isa >= Isa::Vnni;
    case PeakKind::Avx512Bf16: return isa >= Isa::Bf16;
    // The loops live in the *_bf16 file (its code may use AVX-512 BF16); AMX CPUs have it.
    case PeakKind::AmxInt8:
      return isa >= Isa::Bf16 && cpu_features().amx_int8 && amx_tiles_permitted();
    case PeakKind::AmxBf16:
      return isa >= Isa::Bf16 && cpu_features().amx_bf16 && amx_tiles_permitted();
#endif
#if defined(__aarch64__)
    case PeakKind::NeonFma32:
    case PeakKind::NeonS8: return isa >= Isa::Neon;
    case PeakKind::NeonSdot: return isa >= Isa::NeonDot;
    case PeakKind::NeonFp16: return isa >= Isa::NeonFp16;
#endif
    default: return false;
  }
}

double run_peak_loop(PeakKind k, int64_t iters) {
  if (!peak_available(k) || iters < 1) return 0.0;
  int64_t instr = 0;
  switch (k) {
#if defined(__x86_64__)
    case PeakKind::Sse2F32: instr = peak_loop_sse2_f32(iters); break;
    case PeakKind::Avx2Fma32: instr = peak_loop_avx2_fma32(iters); break;
    case PeakKind::Avx2U8S8: instr = peak_loop_avx2_u8s8(iters); break;
    case PeakKind::Avx2S16: instr = peak_loop_avx2_s16(iters); break;
    case PeakKind::Avx512Fma32: instr = peak_loop_avx512_fma32(iters); break;
    case PeakKind::Avx512S16: instr = peak_loop_avx512_s16(iters); break;
    case PeakKind::Avx512Vnni: instr = peak_loop_avx512_vnni(iters); break;
    case PeakKind::Avx512Bf16: instr = peak_loop_avx512_bf16(iters); break;
    case PeakKind::AmxInt8: instr = peak_loop_amx_int8(iters); break;
    case PeakKind::AmxBf16: instr = peak_loop_amx_bf16(iters); break;
#endif
#if defined(__aarch64__)
    case PeakKind::NeonFma32: instr = peak_loop_neon_fma32(iters); break;
    case PeakKind::NeonS8: instr = peak_loop_neon_s8(iters); break;
    case PeakKind::NeonSdot: instr = peak_loop_neon_sdot(iters); break;
    case PeakKind::NeonFp16: instr = peak_loop_neon_fp16(iters); break;
#endif
    default: break;
  }
  return double(instr) * peak_ops_per_instr(k);
}

double measure_peak(PeakKind k, int threads, double seconds) {
  if (!peak_available(k) || threads < 1 || !(seconds > 0)) return 0.0;
  using clock = std::chrono::steady_clock;
  // Calibrate the iteration count on one thread: grow it until a run takes a measurable time
  // (20 ms, or half the requested time when that is shorter), then scale to `seconds`.
  const double calib = seconds < 0.04 ? 0.5 * seconds : 0.02;
  int64_t iters = 1 << 12;
  for (;;) {
    const auto t0 = clock::now();
    run_peak_loop(k, iters);
    const double dt = std::chrono::duration<double>(clock::now() - t0).count();
    if (dt > calib || iters > (int64_t(1) << 50)) {
      const double scaled = double(iters) * seconds / (dt > 0 ? dt : 1e-9);
      iters = scaled < 1 ? 1 : scaled > 9e18 ? int64_t(9e18) : int64_t(scaled);
      break;
    }
    iters *= 4;
  }
  // All threads start together (a spin barrier) and run the same count.
  std::atomic<int> ready{0};
  std::vector<double> ops(static_cast<size_t>(threads), 0.0);
  auto body = [&](int t) {
    ready.fetch_add(1);
    while (ready.load() < threads) std::this_thread::yield();
    ops[size_t(t)] = run_peak_loop(k, iters);
  };
  const auto t0 = clock::now();
  std::vector<std::thread> pool;
  pool.reserve(size_t(threads - 1));
  for (int t = 1; t < threads; ++t) pool.emplace_back(body, t);
  body(0);
  for (std::thread& th : pool) th.join();
  const double dt = std::chrono::duration<double>(clock::now() - t0).count();
  double total = 0;
  for (double o : ops) total += o;
  return dt > 0 ? total / dt * 1e-9 : 0.0;
}

double measure_read_bandwidth_gbs(int threads, size_t bytes) {
  using clock = std::chrono::steady_clock;
  const size_t n = bytes / sizeof(uint64_t) / 64 * 64;  // whole cache lines per thread slice
  if (threads < 1 || n == 0) return 0.0;
  std::unique_ptr<uint64_t[]> buf(new (std::nothrow) uint64_t[n]);
  if (!buf) return 0.0;
  const size_t per = (n / size_t(threads) + 7) / 8 * 8;
  // Runs fn(t, lo, hi) on `threads` threads at once (a spin barrier); returns the seconds from
  // the release to the last thread's end.
  auto run = [&](auto&& fn) {
    std::atomic<int> ready{0};
    std::vector<clock::time_point> end(static_cast<size_t>(threads));
    clock::time_point start;
    auto body = [&](int t) {
      if (ready.fetch_add(1) + 1 == threads) start = clock::now();
      while (ready.load() < threads) std::this_thread::yield();
      const size_t lo = std::min(n, size_t(t) * per), hi = std::min(n, lo + per);
      fn(lo, hi);
      end[size_t(t)] = clock::now();
    };
    std::vector<std::thread> pool;
    pool.reserve(size_t(threads - 1));
    for (int t = 1; t < threads; ++t) pool.emplace_back(body, t);
    body(0);
    for (std::thread& th : pool) th.join();
    clock::time_point last = start;
    for (const clock::time_point& e : end) last = std::max(last, e);
    return std::chrono::duration<double>(last - start).count();
  };
  // First touch from the reading threads (pages land on their nodes), then the timed passes.
  run([&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) buf[i] = i;
  });
  std::atomic<uint64_t> sink{0};
  double best = 0;
  for (int pass = 0; pass < 4; ++pass) {
    const double dt = run([&](size_t lo, size_t hi) {
      const uint64_t* p = buf.get();
      uint64_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
      for (size_t i = lo; i + 4 <= hi; i += 4) {
        s0 += p[i];
        s1 += p[i + 1];
        s2 += p[i + 2];
        s3 += p[i + 3];
      }
      sink.fetch_add(s0 + s1 + s2 + s3, std::memory_order_relaxed);  // keeps the loop
    });
    if (dt > 0) best = std::max(best, double(n * sizeof(uint64_t)) / dt * 1e-9);
  }
  return best;
}

PeakKind peak_for_kernel(const char* name) {
  if (!name) return baseline_kind();
#if defined(__x86_64__)
  // Most specific first: "gemm_u8s8_s32_32x32c4_amx", "flash_bf16_amx",
  // "gemm_u8s8_s32_6x64c4_vnni", "gemm_bf16_f32_6x64k2_avx512bf16", "flash_bf16_vdpbf16ps",
  // "gemm_u8s8_s32_6x32c4_avx512_madd16", "gemm_f32_*_avx512", "flash_f32_avx512*",
  // "gemm_u8s8_s32_*_avx2_maddubs", "gemm_u8s8_s32_6x8c4_avx2_madd16", "gemm_f32_*_avx2",
  // "flash_f32_avx2*"; generic and reference code runs the baseline.
  if (contains(name, "_amx"))
    return contains(name, "u8s8") ? PeakKind::AmxInt8 : PeakKind::AmxBf16;
  if (contains(name, "_vnni")) return PeakKind::Avx512Vnni;
  if (contains(name, "avx512bf16") || contains(name, "vdpbf16ps")) return PeakKind::Avx512Bf16;
  if (contains(name, "avx512"))
    return contains(name, "madd16") ? PeakKind::Avx512S16 : PeakKind::Avx512Fma32;
  if (contains(name, "avx2")) {
    if (contains(name, "maddubs")) return PeakKind::Avx2U8S8;
    if (contains(name, "madd16")) return PeakKind::Avx2S16;
    return PeakKind::Avx2Fma32;
  }
#endif
#if defined(__aarch64__)
  // "gemm_u8s8_s32_4x16c4_neon_dot", "gemm_f16_f16w_4x32_fp16acc_neon_fp16",
  // "gemm_u8s8_s32_4x8c4_neon", "gemm_f32_*_neon", "flash_f32_neon*".
  if (contains(name, "neon_dot")) return PeakKind::NeonSdot;
  if (contains(name, "neon_fp16")) return PeakKind::NeonFp16;
  if (contains(name, "neon"))
    return contains(name, "u8s8") ? PeakKind::NeonS8 : PeakKind::NeonFma32;
#endif
  return baseline_kind();
}

PeakKind peak_for_gemm(WeightType t) { return peak_for_kernel(gemm_kernel_name(t)); }

PeakKind peak_for_gemm(const PackedLinear& w) { return peak_for_kernel(gemm_kernel_name(w)); }

PeakKind peak_for_attention(AttnPrecision p) { return peak_for_kernel(attention_kernel_name(p)); }

}  // namespace ffvo
