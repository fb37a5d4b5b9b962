// Internal interface between the GEMM driver (runtime/src/gemm.cpp) and the per-ISA kernel
// files. A kernel computes one task: rows [m0, m1) of one 64-column panel, over the whole K,
// and stores them through the epilogue. Each output element is produced by exactly one call,
// with K summed in a fixed order, so results do not depend on how tasks meet threads.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ffvo/runtime/gemm.h"

namespace ffvo {
namespace gemm_detail {

// Offsets inside one packed panel (see gemm.h for the layout).
static inline int64_t k_pad4(int64_t k) { return (k + 3) & ~int64_t(3); }
static inline int64_t k_pad2(int64_t k) { return (k + 1) & ~int64_t(1); }
constexpr size_t kS8ColsumOff = 0;
constexpr size_t kS8ScaleOff = 4 * kPanelN;
constexpr size_t kS8BiasOff = 8 * kPanelN;
constexpr size_t kS8WeightOff = 12 * kPanelN;  // 768 bytes, 64-aligned
constexpr size_t kFloatBiasOff = 0;
constexpr size_t kFloatWeightOff = 4 * kPanelN;  // 256 bytes

// Rows one kernel call handles in one pass (its partial-sum buffer); kernels loop over larger
// ranges in passes of this many rows, and the driver sizes tasks to fit one pass.
constexpr int64_t kTaskRowsMax = 120;

// What the activations look like for one call.
enum class AKind : uint8_t {
  F32,   // const float*  [m][lda]
  BF16,  // const uint16_t* [m][lda], K padded to even with zeros (Bf16 level only)
  U8,    // QuantizedRows (q, scale, zero), K padded to 4 with q = zero
};

struct GemmArgs {
  AKind a_kind = AKind::F32;
  const void* a = nullptr;
  int64_t lda = 0;            // elements
  const float* a_scale = nullptr;   // U8
  const int32_t* a_zero = nullptr;  // U8
  int64_t k = 0;               // logical K
  int64_t n = 0;               // logical N
  const uint8_t* w = nullptr;  // first panel
  size_t panel_bytes = 0;
  float* c = nullptr;
  int64_t ldc = 0;
  Epilogue ep;
  int32_t* s32 = nullptr;      // S8 only: write corrected int32 accumulators instead of C
  int64_t ld_s32 = 0;
};

// Computes rows [m0, m1) of panel p (columns p*64 .. min(n, p*64+64)).
using PanelFn = void (*)(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1);
// Quantizes rows [m0, m1) of x into out (format: gemm.h quantize_rows).
using QuantRowsFn = void (*)(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                             const QuantizedRows* out);
// Rounds rows [m0, m1) of x to bf16 into dst[m][ld_dst], zero-padding K to even.
using ToBf16Fn = void (*)(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                          uint16_t* dst, int64_t ld_dst);

struct GemmKernel {
  PanelFn fn = nullptr;
  const char* name = nullptr;
  AKind a_kind = AKind::F32;
  int mr = 6;  // rows per micro-tile, for task sizing
};

// Per-ISA tables (defined in the kernel files). A level's getter returns false when that
// file was not built (non-x86).
bool gemm_kernels_generic(WeightType t, GemmKernel* out);
bool gemm_kernels_avx2(WeightType t, GemmKernel* out);
// S8 layers with narrow weights (PackedLinear::s8_narrow) at the AVX2 level: vpmaddubsw.
bool gemm_kernel_u8s8_narrow_avx2(GemmKernel* out);
bool gemm_kernels_avx512(WeightType t, GemmKernel* out);
bool gemm_kernels_vnni(WeightType t, GemmKernel* out);
bool gemm_kernels_bf16(WeightType t, GemmKernel* out);
bool gemm_kernel_u8s8_avx512(GemmKernel* out);  // AVX-512 without VNNI (vpmaddwd widening)
bool gemm_kernel_u8s8_amx(GemmKernel* out);     // false when AMX is absent or not permitted

void quant_rows_generic(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                        const QuantizedRows* out);
void quant_rows_avx2(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                     const QuantizedRows* out);
void quant_rows_avx512(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                       const QuantizedRows* out);
void to_bf16_rows_bf16(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                       uint16_t* dst, int64_t ld_dst);

// Scalar epilogue for one row segment: y[j] are the finished dot products (dequantized),
// columns n0 .. n0+cols of row m. Shared by the generic kernels and by tests' references.
void epilogue_row_scalar(const GemmArgs& g, int64_t m, int64_t n0, int64_t cols, const float* bias,
                         float* y);

float gelu_exact(float x);

}  // namespace gemm_detail
}  // namespace ffvo
