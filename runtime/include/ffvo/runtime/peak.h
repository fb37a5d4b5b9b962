// Register-only peak loops: the in-process ceiling that every benchmark's figure is compared
// with ("% of peak"), one per instruction family the kernels compute with, chosen at run time.
//
// Each loop repeats one instruction (or a fixed short sequence) on many independent accumulator
// registers - 12 ymm (of 16) for AVX2, 24 zmm / NEON v registers for AVX-512 and aarch64, 4
// tiles for AMX - and touches no memory, so its rate is the core's issue limit for that
// instruction. The loops are inline assembly in per-ISA files (runtime/kernels/peak_*.cpp):
// GCC 12 kept an array of 24 __m512 intrinsic accumulators partly in memory (a store per
// instruction), which measured half the real peak. A loop runs only where peak_available().
//
// The cores are often shared (CI machines, vehicles): measure the peak in the same process,
// on the same threads, right before and after the timed work, and report the ratio.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ffvo/runtime/attention.h"
#include "ffvo/runtime/gemm.h"

namespace ffvo {

// Operations per instruction: a multiply-add counts 2 (FLOP or integer OP).
enum class PeakKind : int {
  Sse2F32 = 0,  // mulps / addps xmm (x86-64 baseline: the generic kernels), 4 per instruction
  Avx2Fma32,    // vfmadd231ps ymm, 16
  Avx2U8S8,     // vpmaddubsw ymm + vpmaddwd ymm (ones) + vpaddd ymm, 64 per vpmaddubsw
  Avx2S16,      // vpmaddwd ymm + vpaddd ymm, 32 per vpmaddwd
  Avx512Fma32,  // vfmadd231ps zmm, 32
  Avx512S16,    // vpmaddwd zmm + vpaddd zmm, 64 per vpmaddwd
  Avx512Vnni,   // vpdpbusd zmm, 128
  Avx512Bf16,   // vdpbf16ps zmm, 64
  AmxInt8,      // tdpbusd on 16 x 64-byte tiles, 32768
  AmxBf16,      // tdpbf16ps on 16 x 64-byte tiles, 16384
  NeonFma32,    // fmla v.4s, 8
  NeonS8,       // smull v.8h (s8 x s8) + sadalp v.4s, 16 per smull
  NeonSdot,     // sdot v.4s (dotprod), 32
  NeonFp16,     // fmla v.8h (fp16 arithmetic), 16
};
constexpr int kPeakKindCount = 14;

// Stable short name ("avx2_fma_f32", "avx512_vnni_u8s8", "amx_int8", ...), for logs and JSON.
const char* peak_kind_name(PeakKind k);
// The instructions the loop repeats, e.g. "vfmadd231ps ymm".
const char* peak_kind_instructions(PeakKind k);
// Parses a peak_kind_name(); false for an unknown name.
bool parse_peak_kind(const char* name, PeakKind* out);

// Whether this CPU and OS can run the loop (cpu_features() / detected_isa(); AMX also needs
// amx_tiles_permitted()). The machine's capability, not the FFVO_MAX_ISA cap. Always false for
// the other architecture's kinds.
bool peak_available(PeakKind k);
double peak_ops_per_instr(PeakKind k);

// Runs the loop `iters` times on the calling thread; returns the operations done (0 where the
// loop is not available).
double run_peak_loop(PeakKind k, int64_t iters);

// G(FL)OP/s of `threads` copies of the loop running at once, each about `seconds` long: the
// iteration count is calibrated on one thread, then all threads start together. 0 where the
// loop is not available.
double measure_peak(PeakKind k, int threads, double seconds = 0.2);

// Memory read bandwidth in GB/s (1e9 bytes/s): `threads` threads stream-read disjoint slices of
// one buffer of `bytes` (default 256 MiB, far beyond the last-level cache), a few passes, the
// best pass counts. The memory term of a roofline bound (ffvo bench --roofline). Generic code
// (a summing loop the compiler vectorizes at the baseline ISA); 0 for threads < 1 or a buffer
// that cannot be allocated.
double measure_read_bandwidth_gbs(int threads, size_t bytes = size_t(256) << 20);

// The peak of the instruction family a kernel computes with, from its name (gemm_kernel_name,
// attention_kernel_name). Generic / reference code maps to the architecture's baseline loop
// (Sse2F32, NeonFma32). Always an available kind for a kernel that runs on this CPU.
PeakKind peak_for_kernel(const char* kernel_name);
// The same for the kernel linear() uses now: for weight type t at the active ISA level, or for
// one packed layer (S8: its s8_narrow() picks the kernel), or for attention at a precision.
PeakKind peak_for_gemm(WeightType t);
PeakKind peak_for_gemm(const PackedLinear& w);
PeakKind peak_for_attention(AttnPrecision p);

}  // namespace ffvo
