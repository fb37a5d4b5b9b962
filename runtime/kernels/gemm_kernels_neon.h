// Internal: the aarch64 GEMM kernel tables (gemm_*_neon*.cpp), picked by runtime/src/gemm.cpp
// from the active level (Neon < NeonDot < NeonFp16). They read the same packed panels as every
// other level (gemm.h), so one packed blob serves x86 and Arm alike.
#pragma once
#include "gemm_kernels.h"

namespace ffvo {
namespace gemm_detail {

#if defined(__aarch64__)
// Neon: f32 FMA for f32 / f16 / bf16 weights (f16 and bf16 widened to f32 in registers, exact),
// S8 through gemm_kernel_u8s8_neon.
bool gemm_kernels_neon(WeightType t, GemmKernel* out);
// Neon without dotprod: u8 activations shifted to s8, SMULL + SADALP, exact int32 sums.
bool gemm_kernel_u8s8_neon(GemmKernel* out);
// NeonDot: S8 only (SDOT, exact int32 sums); other types fall through to gemm_kernels_neon.
bool gemm_kernels_neon_dot(WeightType t, GemmKernel* out);
// NeonFp16: F16 weights with fp16 arithmetic (activations rounded to fp16, FMLA .8h, partial
// sums of kF16Block products flushed to f32). Less accurate than the f32 paths (bound in
// gemm_f16_4x32_neon_fp16.cpp, docs/aarch64.md), so linear() uses it only when
// FFVO_NEON_FP16_GEMM=1; gemm_kernels_neon_fp16 returns false otherwise.
bool gemm_kernels_neon_fp16(WeightType t, GemmKernel* out);
// The fp16-arithmetic kernel itself, regardless of FFVO_NEON_FP16_GEMM (tests).
void gemm_kernel_f16_fp16arith_neon(GemmKernel* out);
constexpr int kF16Block = 16;

namespace {  // internal linkage: each including file is compiled with its own -march

// Stores rows of a tile from int32 sums over the s8-shifted activations:
//   Σ_k (q − 128)·w = Σ_k q·w − 128·colsum, so the exact sum the generic level computes,
//   Σ_k (q − zero)·w, is that plus (128 − zero)·colsum.
// Done in uint32 (wrap-around): the final value fits int32 (|.| < 2^31, pack_linear limits K),
// so it is bit-identical to the generic kernel's; dequantization and the epilogue are the
// generic level's expressions, so the f32 outputs are bit-identical too.
inline void finish_s8_rows_shifted(const GemmArgs& g, const uint8_t* pan, int64_t m, int mr,
                                   int64_t n0, int64_t cols, int32_t* acc /* [mr][kPanelN] */) {
  const int32_t* colsum = reinterpret_cast<const int32_t*>(pan + kS8ColsumOff);
  const float* wscale = reinterpret_cast<const float*>(pan + kS8ScaleOff);
  const float* bias = reinterpret_cast<const float*>(pan + kS8BiasOff);
  float y[kPanelN];
  for (int r = 0; r < mr; ++r) {
    int32_t* ar = acc + r * kPanelN;
    const uint32_t shift = uint32_t(128 - g.a_zero[m + r]);
    for (int64_t j = 0; j < cols; ++j) ar[j] = int32_t(uint32_t(ar[j]) + shift * uint32_t(colsum[j]));
    if (g.s32) {
      for (int64_t j = 0; j < cols; ++j) g.s32[(m + r) * g.ld_s32 + n0 + j] = ar[j];
      continue;
    }
    const float sa = g.a_scale[m + r];
    for (int64_t j = 0; j < cols; ++j) y[j] = float(ar[j]) * (sa * wscale[j]);
    epilogue_row_scalar(g, m + r, n0, cols, bias, y);
  }
}

// One S8 panel for the 4-row int8 kernels (plain NEON and SDOT differ only in their tile and its
// column width): 4-row blocks over [m0, m1), tiles[mr - 1] sums one column block of kColBlock
// into acc, then finish_s8_rows_shifted stores the rows.
using S8Tile = void (*)(const uint8_t* a, int64_t lda, const int8_t* w, int64_t groups, int c0,
                        int32_t* acc);
inline void s8_panel_4rows(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1, int col_block,
                           const S8Tile (&tiles)[4]) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const int8_t* w = reinterpret_cast<const int8_t*>(pan + kS8WeightOff);
  const uint8_t* a = static_cast<const uint8_t*>(g.a);
  const int64_t groups = k_pad4(g.k) / 4;
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  alignas(64) int32_t acc[4 * kPanelN];
  for (int64_t m = m0; m < m1; m += 4) {
    const int mr = m1 - m < 4 ? int(m1 - m) : 4;
    const uint8_t* am = a + m * g.lda;
    for (int c0 = 0; c0 < cols; c0 += col_block)  // column blocks past `cols` are padding
      tiles[mr - 1](am, g.lda, w, groups, c0, acc);
    finish_s8_rows_shifted(g, pan, m, mr, n0, cols, acc);
  }
}

}  // namespace
#endif

}  // namespace gemm_detail
}  // namespace ffvo
