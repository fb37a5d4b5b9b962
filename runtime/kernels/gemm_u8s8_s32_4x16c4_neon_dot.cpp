// int8 GEMM with SDOT (Armv8.2 dotprod: Cortex-A55/A76/A78, Neoverse): u8 activations shifted
// to s8 (q − 128) × s8 weights, exact int32 sums over the whole K; the shift is undone with the
// column sums (finish_s8_rows_shifted), so the sums equal the generic kernel's bit for bit.
// (USDOT would take the u8 activations directly but needs i8mm, Armv8.6.)
// The packed S8 panel already has SDOT's shape: 16 bytes = 4 columns × one 4-byte k group.
// Tile: up to 4 rows × 16 columns (16 accumulators); 16 bytes of A per row cover 4 k groups,
// one SDOT by lane per (row, 4-column vector, group).
#include <arm_neon.h>

#include <cstring>

#include "gemm_kernels_neon.h"

namespace ffvo {
namespace gemm_detail {
namespace {

constexpr int kMr = 4;

template <int L, int MR>
inline void dot_group(int32x4_t (&acc)[MR][4], const int8_t* wq, const int8x16_t (&av)[MR]) {
  int8x16_t w[4];
  for (int i = 0; i < 4; ++i) w[i] = vld1q_s8(wq + 16 * i);
  for (int r = 0; r < MR; ++r)
    for (int i = 0; i < 4; ++i) acc[r][i] = vdotq_laneq_s32(acc[r][i], w[i], av[r], L);
}

template <int MR>
void tile(const uint8_t* a, int64_t lda, const int8_t* w, int64_t groups, int c0, int32_t* acc_out) {
  int32x4_t acc[MR][4];
  for (int r = 0; r < MR; ++r)
    for (int i = 0; i < 4; ++i) acc[r][i] = vdupq_n_s32(0);
  const int8x16_t flip = vdupq_n_s8(-128);
  const int64_t gstep = 4 * kPanelN;  // bytes of one k group in the panel
  int64_t q = 0;
  for (; q + 4 <= groups; q += 4) {  // 16 bytes of A per row: within k_padded <= lda
    int8x16_t av[MR];
    for (int r = 0; r < MR; ++r)
      av[r] = veorq_s8(vreinterpretq_s8_u8(vld1q_u8(a + r * lda + 4 * q)), flip);
    const int8_t* wq = w + q * gstep + 4 * c0;
    dot_group<0, MR>(acc, wq, av);
    dot_group<1, MR>(acc, wq + gstep, av);
    dot_group<2, MR>(acc, wq + 2 * gstep, av);
    dot_group<3, MR>(acc, wq + 3 * gstep, av);
  }
  for (; q < groups; ++q) {  // last 1-3 groups: one 4-byte broadcast per row
    int8x16_t av[MR];
    for (int r = 0; r < MR; ++r) {
      uint32_t word;
      std::memcpy(&word, a + r * lda + 4 * q, 4);
      av[r] = veorq_s8(vreinterpretq_s8_u32(vdupq_n_u32(word)), flip);
    }
    dot_group<0, MR>(acc, w + q * gstep + 4 * c0, av);
  }
  for (int r = 0; r < MR; ++r)
    for (int i = 0; i < 4; ++i) vst1q_s32(acc_out + r * kPanelN + c0 + 4 * i, acc[r][i]);
}

void panel(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  static constexpr S8Tile kTiles[4] = {tile<1>, tile<2>, tile<3>, tile<4>};
  s8_panel_4rows(g, p, m0, m1, 16, kTiles);
}

}  // namespace

bool gemm_kernels_neon_dot(WeightType t, GemmKernel* out) {
  if (t != WeightType::S8) return false;
  *out = {panel, "gemm_u8s8_s32_4x16c4_neon_dot", AKind::U8, kMr};
  return true;
}

}  // namespace gemm_detail
}  // namespace ffvo
