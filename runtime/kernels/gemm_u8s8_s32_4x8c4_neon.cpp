// NEON int8 GEMM for aarch64 CPUs without dotprod (Cortex-A53/A57/A72/A73): u8 activations ×
// s8 weights, exact int32 sums over the whole K. The u8 activations are shifted to s8 (q − 128,
// an XOR with 0x80) so that SMULL multiplies 8 byte pairs at once into s16 (|product| ≤ 2^14,
// no overflow), and SADALP adds neighbouring products into s32 lanes. The shift is undone
// exactly with the column sums (finish_s8_rows_shifted).
// Tile: up to 4 rows × 8 columns; per 4-byte k group, 2 weight loads (8 columns × 4 k) and one
// 4-byte broadcast per row. Each accumulator holds 2 columns × 2 k-pair partial sums; one
// pairwise add (ADDP) at the end leaves one sum per column.
#include <arm_neon.h>

#include <cstring>

#include "gemm_kernels_neon.h"

namespace ffvo {
namespace gemm_detail {
namespace {

constexpr int kMr = 4;

template <int MR>
void tile(const uint8_t* a, int64_t lda, const int8_t* w, int64_t groups, int c0, int32_t* acc_out) {
  int32x4_t acc[MR][4];
  for (int r = 0; r < MR; ++r)
    for (int i = 0; i < 4; ++i) acc[r][i] = vdupq_n_s32(0);
  const int8x16_t flip = vdupq_n_s8(-128);
  for (int64_t q = 0; q < groups; ++q) {
    const int8_t* wq = w + q * 4 * kPanelN + 4 * c0;
    const int8x16_t w0 = vld1q_s8(wq), w1 = vld1q_s8(wq + 16);
    for (int r = 0; r < MR; ++r) {
      uint32_t word;
      std::memcpy(&word, a + r * lda + 4 * q, 4);
      const int8x16_t av = veorq_s8(vreinterpretq_s8_u32(vdupq_n_u32(word)), flip);
      const int8x8_t avl = vget_low_s8(av);
      acc[r][0] = vpadalq_s16(acc[r][0], vmull_s8(vget_low_s8(w0), avl));
      acc[r][1] = vpadalq_s16(acc[r][1], vmull_high_s8(w0, av));
      acc[r][2] = vpadalq_s16(acc[r][2], vmull_s8(vget_low_s8(w1), avl));
      acc[r][3] = vpadalq_s16(acc[r][3], vmull_high_s8(w1, av));
    }
  }
  for (int r = 0; r < MR; ++r) {
    vst1q_s32(acc_out + r * kPanelN + c0, vpaddq_s32(acc[r][0], acc[r][1]));
    vst1q_s32(acc_out + r * kPanelN + c0 + 4, vpaddq_s32(acc[r][2], acc[r][3]));
  }
}

void panel(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  static constexpr S8Tile kTiles[4] = {tile<1>, tile<2>, tile<3>, tile<4>};
  s8_panel_4rows(g, p, m0, m1, 8, kTiles);
}

}  // namespace

bool gemm_kernel_u8s8_neon(GemmKernel* out) {
  *out = {panel, "gemm_u8s8_s32_4x8c4_neon", AKind::U8, kMr};
  return true;
}

}  // namespace gemm_detail
}  // namespace ffvo
