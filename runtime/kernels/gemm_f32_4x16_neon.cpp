// NEON float GEMM (every aarch64 CPU): micro-tiles of up to 4 rows × 16 columns, 16 f32x4
// accumulators, one broadcast A element per row and k (LD1R) against 4 weight vectors (FMLA).
// The 64-column panel is done as 4 such column blocks per row tile, then the scalar epilogue
// (the same code as the generic level) stores the rows. f16 weights are widened with FCVTL and
// bf16 pairs by a 16-bit shift (bf16 is the top half of an f32): both exact, so every weight
// type is plain f32 FMA over K in order.
#include <arm_neon.h>

#include "gemm_kernels_neon.h"

namespace ffvo {
namespace gemm_detail {
namespace {

enum WKind { kF32 = 0, kF16 = 1, kBf16 = 2 };
constexpr int kMr = 4;

// Weights of row k, columns c0 .. c0+15 of the panel, as f32.
template <int KIND>
inline void load_w(const uint8_t* wp, int64_t k, int c0, float32x4_t w[4]) {
  if (KIND == kF32) {
    const float* r = reinterpret_cast<const float*>(wp) + k * kPanelN + c0;
    for (int i = 0; i < 4; ++i) w[i] = vld1q_f32(r + 4 * i);
  } else if (KIND == kF16) {
    const uint16_t* r = reinterpret_cast<const uint16_t*>(wp) + k * kPanelN + c0;
    for (int i = 0; i < 2; ++i) {
      const float16x8_t h = vreinterpretq_f16_u16(vld1q_u16(r + 8 * i));
      w[2 * i] = vcvt_f32_f16(vget_low_f16(h));
      w[2 * i + 1] = vcvt_high_f32_f16(h);
    }
  } else {
    // Pair layout: element (k, j) at [k/2][j][k%2]; LD2 splits the pairs into even / odd k.
    const uint16_t* r = reinterpret_cast<const uint16_t*>(wp) + (k >> 1) * 2 * kPanelN + 2 * c0;
    for (int i = 0; i < 2; ++i) {
      const uint16x8x2_t pr = vld2q_u16(r + 16 * i);
      const uint16x8_t h = (k & 1) ? pr.val[1] : pr.val[0];
      w[2 * i] = vreinterpretq_f32_u32(vshll_n_u16(vget_low_u16(h), 16));
      w[2 * i + 1] = vreinterpretq_f32_u32(vshll_high_n_u16(h, 16));
    }
  }
}

// y[r][c0 .. c0+15] = Σ_k a[r][k]·w[k][c0 ..] for MR rows.
template <int KIND, int MR>
void tile(const float* a, int64_t lda, const uint8_t* wp, int64_t kk, int c0, float* y) {
  float32x4_t acc[MR][4];
  for (int r = 0; r < MR; ++r)
    for (int i = 0; i < 4; ++i) acc[r][i] = vdupq_n_f32(0.0f);
  for (int64_t k = 0; k < kk; ++k) {
    float32x4_t w[4];
    load_w<KIND>(wp, k, c0, w);
    for (int r = 0; r < MR; ++r) {
      const float32x4_t av = vld1q_dup_f32(a + r * lda + k);
      for (int i = 0; i < 4; ++i) acc[r][i] = vfmaq_f32(acc[r][i], w[i], av);
    }
  }
  for (int r = 0; r < MR; ++r)
    for (int i = 0; i < 4; ++i) vst1q_f32(y + r * kPanelN + c0 + 4 * i, acc[r][i]);
}

template <int KIND>
void panel(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const float* bias = reinterpret_cast<const float*>(pan + kFloatBiasOff);
  const uint8_t* wp = pan + kFloatWeightOff;
  const float* a = static_cast<const float*>(g.a);
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  alignas(64) float y[kMr * kPanelN];
  for (int64_t m = m0; m < m1; m += kMr) {
    const int mr = m1 - m < kMr ? int(m1 - m) : kMr;
    const float* am = a + m * g.lda;
    for (int c0 = 0; c0 < cols; c0 += 16) {  // column blocks past `cols` are padding: skipped
      switch (mr) {
        case 4: tile<KIND, 4>(am, g.lda, wp, g.k, c0, y); break;
        case 3: tile<KIND, 3>(am, g.lda, wp, g.k, c0, y); break;
        case 2: tile<KIND, 2>(am, g.lda, wp, g.k, c0, y); break;
        default: tile<KIND, 1>(am, g.lda, wp, g.k, c0, y); break;
      }
    }
    for (int r = 0; r < mr; ++r) epilogue_row_scalar(g, m + r, n0, cols, bias, y + r * kPanelN);
  }
}

}  // namespace

bool gemm_kernels_neon(WeightType t, GemmKernel* out) {
  switch (t) {
    case WeightType::F32: *out = {panel<kF32>, "gemm_f32_f32_4x16_neon", AKind::F32, kMr}; return true;
    case WeightType::F16: *out = {panel<kF16>, "gemm_f32_f16w_4x16_neon", AKind::F32, kMr}; return true;
    case WeightType::BF16: *out = {panel<kBf16>, "gemm_f32_bf16w_4x16k2_neon", AKind::F32, kMr}; return true;
    case WeightType::S8: return gemm_kernel_u8s8_neon(out);
  }
  return false;
}

}  // namespace gemm_detail
}  // namespace ffvo
