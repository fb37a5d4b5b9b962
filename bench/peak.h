// Register-only peak loops: the in-process ceiling each GEMM figure is compared with. Each
// loop runs 24 independent accumulator chains (enough to cover latency × ports on current
// x86 cores) and touches no memory. The bench files are built for baseline x86-64, so the
// loops carry their own target attributes and are only called when the CPU has the ISA.
#pragma once
// GCC 12 warns inside its own AVX-512 intrinsic headers (the `__Y = __Y` idiom, GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "amx_tiles.h"

namespace ffvo_bench {

// AmxBf16: TDPBF16PS on tiles (call only where the CPU has AMX-BF16 and
// ffvo::amx_tiles_permitted(), e.g. when attention_kernel_name() says "flash_bf16_amx").
enum class PeakKind { Fma32, Vnni8, Bf16, AmxBf16 };

// Operations (FLOP or integer OP: a multiply-add counts 2) per instruction, 512-bit forms.
inline double peak_ops_per_instr(PeakKind k) {
  switch (k) {
    case PeakKind::Fma32: return 2.0 * 16;
    case PeakKind::Vnni8: return 2.0 * 64;
    case PeakKind::Bf16: return 2.0 * 32;
    case PeakKind::AmxBf16: return 2.0 * 16 * 16 * 32;  // a 16 x 16 tile, 32 bf16 per row
  }
  return 0;
}

// The loops are inline assembly: GCC 12 keeps an array of 24 __m512 accumulators partly in
// memory (a store per instruction), which measured half the real peak.
#define FFVO_PEAK_ASM(OP)                                                   \
  __asm__ volatile(                                                          \
      "vpbroadcastd %[a], %%zmm0\n"                                         \
      "vpbroadcastd %[b], %%zmm1\n" ZERO24                                  \
      "1:\n" OP24(OP) "dec %[n]\n"                                          \
      "jnz 1b\n"                                                             \
      : [n] "+r"(iters)                                                      \
      : [a] "m"(a_bits), [b] "m"(b_bits)                                     \
      : CLOBBERS, "cc")
#define ZERO24 "vpxord %%zmm8, %%zmm8, %%zmm8\n""vpxord %%zmm9, %%zmm9, %%zmm9\n""vpxord %%zmm10, %%zmm10, %%zmm10\n""vpxord %%zmm11, %%zmm11, %%zmm11\n""vpxord %%zmm12, %%zmm12, %%zmm12\n""vpxord %%zmm13, %%zmm13, %%zmm13\n""vpxord %%zmm14, %%zmm14, %%zmm14\n""vpxord %%zmm15, %%zmm15, %%zmm15\n""vpxord %%zmm16, %%zmm16, %%zmm16\n""vpxord %%zmm17, %%zmm17, %%zmm17\n""vpxord %%zmm18, %%zmm18, %%zmm18\n""vpxord %%zmm19, %%zmm19, %%zmm19\n""vpxord %%zmm20, %%zmm20, %%zmm20\n""vpxord %%zmm21, %%zmm21, %%zmm21\n""vpxord %%zmm22, %%zmm22, %%zmm22\n""vpxord %%zmm23, %%zmm23, %%zmm23\n""vpxord %%zmm24, %%zmm24, %%zmm24\n""vpxord %%zmm25, %%zmm25, %%zmm25\n""vpxord %%zmm26, %%zmm26, %%zmm26\n""vpxord %%zmm27, %%zmm27, %%zmm27\n""vpxord %%zmm28, %%zmm28, %%zmm28\n""vpxord %%zmm29, %%zmm29, %%zmm29\n""vpxord %%zmm30, %%zmm30, %%zmm30\n""vpxord %%zmm31, %%zmm31, %%zmm31\n"
#define OP24(OP) OP " %%zmm1, %%zmm0, %%zmm8\n" OP " %%zmm1, %%zmm0, %%zmm9\n" OP " %%zmm1, %%zmm0, %%zmm10\n" OP " %%zmm1, %%zmm0, %%zmm11\n" OP " %%zmm1, %%zmm0, %%zmm12\n" OP " %%zmm1, %%zmm0, %%zmm13\n" OP " %%zmm1, %%zmm0, %%zmm14\n" OP " %%zmm1, %%zmm0, %%zmm15\n" OP " %%zmm1, %%zmm0, %%zmm16\n" OP " %%zmm1, %%zmm0, %%zmm17\n" OP " %%zmm1, %%zmm0, %%zmm18\n" OP " %%zmm1, %%zmm0, %%zmm19\n" OP " %%zmm1, %%zmm0, %%zmm20\n" OP " %%zmm1, %%zmm0, %%zmm21\n" OP " %%zmm1, %%zmm0, %%zmm22\n" OP " %%zmm1, %%zmm0, %%zmm23\n" OP " %%zmm1, %%zmm0, %%zmm24\n" OP " %%zmm1, %%zmm0, %%zmm25\n" OP " %%zmm1, %%zmm0, %%zmm26\n" OP " %%zmm1, %%zmm0, %%zmm27\n" OP " %%zmm1, %%zmm0, %%zmm28\n" OP " %%zmm1, %%zmm0, %%zmm29\n" OP " %%zmm1, %%zmm0, %%zmm30\n" OP " %%zmm1, %%zmm0, %%zmm31\n"
#define CLOBBERS "xmm0", "xmm1", "xmm8", "xmm9", "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "xmm15", "xmm16", "xmm17", "xmm18", "xmm19", "xmm20", "xmm21", "xmm22", "xmm23", "xmm24", "xmm25", "xmm26", "xmm27", "xmm28", "xmm29", "xmm30", "xmm31"

// Each returns the number of instructions it retired.
__attribute__((target("avx512f,fma"))) inline int64_t peak_loop_fma(int64_t iters) {
  const int64_t n = iters;
  const uint32_t a_bits = 0x3a83126fu, b_bits = 0x3f7fbe77u;  // 1e-3f, 0.999f
  FFVO_PEAK_ASM("vfmadd231ps");
  return n * 24;
}

__attribute__((target("avx512f,avx512bw,avx512vnni"))) inline int64_t peak_loop_vnni(int64_t iters) {
  const int64_t n = iters;
  const uint32_t a_bits = 0x01020304u, b_bits = 0x05060708u;
  FFVO_PEAK_ASM("vpdpbusd");
  return n * 24;
}

__attribute__((target("avx512f,avx512bw,avx512bf16"))) inline int64_t peak_loop_bf16(int64_t iters) {
  const int64_t n = iters;
  const uint32_t a_bits = 0x3f803f80u, b_bits = 0x3a833a83u;  // bf16 pairs (1, 1), (1e-3, 1e-3)
  FFVO_PEAK_ASM("vdpbf16ps");
  return n * 24;
}

// Four independent accumulator tiles (the attention kernel's 2 x 2 block), A and B tiles loaded
// once from a zero buffer: register tiles only, as the loops above.
inline int64_t peak_loop_amx_bf16(int64_t iters) {
  alignas(64) static const uint8_t zeros[1024] = {};
  const int64_t n = iters, stride = 64;
  ffvo::amx::configure_tiles();
  __asm__ volatile(
      "tilezero %%tmm0\n\ttilezero %%tmm1\n\ttilezero %%tmm2\n\ttilezero %%tmm3\n\t"
      "tileloadd (%[z],%[s],1), %%tmm4\n\ttileloadd (%[z],%[s],1), %%tmm5\n\t"
      "tileloadd (%[z],%[s],1), %%tmm6\n\ttileloadd (%[z],%[s],1), %%tmm7\n\t"
      "1:\n\t"
      "tdpbf16ps %%tmm6, %%tmm4, %%tmm0\n\ttdpbf16ps %%tmm7, %%tmm4, %%tmm1\n\t"
      "tdpbf16ps %%tmm6, %%tmm5, %%tmm2\n\ttdpbf16ps %%tmm7, %%tmm5, %%tmm3\n\t"
      "dec %[n]\n\tjnz 1b\n\t"
      : [n] "+r"(iters)
      : [z] "r"(zeros), [s] "r"(stride)
      : "cc", "memory");
  ffvo::amx::release_tiles();
  return n * 4;
}

#undef FFVO_PEAK_ASM
#undef ZERO24
#undef OP24
#undef CLOBBERS

inline double peak_run_once(PeakKind k, int64_t iters) {
  int64_t instr = 0;
  switch (k) {
    case PeakKind::Fma32: instr = peak_loop_fma(iters); break;
    case PeakKind::Vnni8: instr = peak_loop_vnni(iters); break;
    case PeakKind::Bf16: instr = peak_loop_bf16(iters); break;
    case PeakKind::AmxBf16: instr = peak_loop_amx_bf16(iters); break;
  }
  return double(instr) * peak_ops_per_instr(k);
}

// G(FL)OP/s of `threads` copies of the loop running at once (each about `seconds` long).
inline double measure_peak(PeakKind k, int threads, double seconds = 0.2) {
  // Calibrate iterations on one thread.
  int64_t iters = 1 << 16;
  for (;;) {
    auto t0 = std::chrono::steady_clock::now();
    peak_run_once(k, iters);
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (dt > 0.02) {
      iters = int64_t(double(iters) * seconds / dt);
      break;
    }
    iters *= 4;
  }
  std::atomic<int> ready{0};
  std::vector<double> ops(static_cast<size_t>(threads));
  auto body = [&](int t) {
    ready.fetch_add(1);
    while (ready.load() < threads) {
    }
    ops[size_t(t)] = peak_run_once(k, iters);
  };
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> th;
  for (int t = 1; t < threads; ++t) th.emplace_back(body, t);
  body(0);
  for (auto& x : th) x.join();
  double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double total = 0;
  for (double o : ops) total += o;
  return total / dt * 1e-9;
}

}  // namespace ffvo_bench
