// F16 weights with fp16 arithmetic (Armv8.2 FEAT_FP16: Cortex-A55/A76/A78, Neoverse N1/V1):
// 8 products per FMLA .8h, twice the f32 rate, and the weights are used as stored (no widening).
// Opt-in (FFVO_NEON_FP16_GEMM=1), because it is less accurate than the f32 path:
//   - each activation is rounded to fp16 (relative error ≤ u = 2^-11),
//   - products are summed in fp16 over blocks of kF16Block = 16 k (one rounding per FMLA),
//   - each block's sum is widened and added in f32 (error of order 2^-24, negligible).
// Bound per output (standard γ_n analysis with n = kF16Block + 1 fp16 roundings per term):
//   |y − y_exact| ≤ (kF16Block + 1)·u/(1 − (kF16Block + 1)·u) · Σ_k |a_k·w_k|  ≈ 8.4e-3 · Σ|a·w|
// (measured worst ≈ 1e-3 · Σ|a·w| on random data, tests/runtime/test_gemm_neon.cpp). fp16
// overflows at 65504: activations and 16-term partial sums must stay below that (LayerNorm'd
// transformer activations do; raw pixel-scale inputs may not).
// Tile: up to 4 rows × 32 columns (16 f16x8 accumulators), one broadcast fp16 A per row and k.
#include <arm_neon.h>

#include "gemm_kernels_neon.h"

#include <cstdlib>

namespace ffvo {
namespace gemm_detail {
namespace {

constexpr int kMr = 4;

template <int MR>
void tile(const float* a, int64_t lda, const uint16_t* wp, int64_t kk, int c0, float* y) {
  for (int r = 0; r < MR; ++r)
    for (int j = 0; j < 32; ++j) y[r * kPanelN + c0 + j] = 0.0f;
  for (int64_t kb = 0; kb < kk; kb += kF16Block) {
    const int64_t ke = kb + kF16Block < kk ? kb + kF16Block : kk;
    float16x8_t acc[MR][4];
    for (int r = 0; r < MR; ++r)
      for (int i = 0; i < 4; ++i) acc[r][i] = vdupq_n_f16(0);
    for (int64_t k = kb; k < ke; ++k) {
      const uint16_t* wr = wp + k * kPanelN + c0;
      float16x8_t w[4];
      for (int i = 0; i < 4; ++i) w[i] = vreinterpretq_f16_u16(vld1q_u16(wr + 8 * i));
      for (int r = 0; r < MR; ++r) {
        const float16x8_t av = vdupq_n_f16(static_cast<float16_t>(a[r * lda + k]));
        for (int i = 0; i < 4; ++i) acc[r][i] = vfmaq_f16(acc[r][i], w[i], av);
      }
    }
    for (int r = 0; r < MR; ++r) {
      float* yr = y + r * kPanelN + c0;
      for (int i = 0; i < 4; ++i) {
        vst1q_f32(yr + 8 * i, vaddq_f32(vld1q_f32(yr + 8 * i), vcvt_f32_f16(vget_low_f16(acc[r][i]))));
        vst1q_f32(yr + 8 * i + 4, vaddq_f32(vld1q_f32(yr + 8 * i + 4), vcvt_high_f32_f16(acc[r][i])));
      }
    }
  }
}

void panel(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const float* bias = reinterpret_cast<const float*>(pan + kFloatBiasOff);
  const uint16_t* wp = reinterpret_cast<const uint16_t*>(pan + kFloatWeightOff);
  const float* a = static_cast<const float*>(g.a);
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  alignas(64) float y[kMr * kPanelN];
  for (int64_t m = m0; m < m1; m += kMr) {
    const int mr = m1 - m < kMr ? int(m1 - m) : kMr;
    const float* am = a + m * g.lda;
    for (int c0 = 0; c0 < cols; c0 += 32) {  // column blocks past `cols` are padding: skipped
      switch (mr) {
        case 4: tile<4>(am, g.lda, wp, g.k, c0, y); break;
        case 3: tile<3>(am, g.lda, wp, g.k, c0, y); break;
        case 2: tile<2>(am, g.lda, wp, g.k, c0, y); break;
        default: tile<1>(am, g.lda, wp, g.k, c0, y); break;
      }
    }
    for (int r = 0; r < mr; ++r) epilogue_row_scalar(g, m + r, n0, cols, bias, y + r * kPanelN);
  }
}

bool fp16_gemm_wanted() {
  static const bool on = [] {
    const char* s = std::getenv("FFVO_NEON_FP16_GEMM");
    return s && *s && *s != '0';
  }();
  return on;
}

}  // namespace

void gemm_kernel_f16_fp16arith_neon(GemmKernel* out) {
  *out = {panel, "gemm_f16_f16w_4x32_fp16acc_neon_fp16", AKind::F32, kMr};
}

bool gemm_kernels_neon_fp16(WeightType t, GemmKernel* out) {
  if (t != WeightType::F16 || !fp16_gemm_wanted()) return false;
  gemm_kernel_f16_fp16arith_neon(out);
  return true;
}

}  // namespace gemm_detail
}  // namespace ffvo
