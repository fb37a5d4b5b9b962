// AVX512-VNNI int8 GEMM: u8 activations × s8 weights, int32 accumulation over the whole K.
// 6 rows × 64 columns = 24 zmm accumulators; per 4-byte k group, 4 weight loads (64 columns ×
// 4 k) and one 4-byte broadcast per row feed 24 vpdpbusd.
// GCC 12 warns inside its own AVX-512 intrinsic headers (the `__Y = __Y` idiom, GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include "gemm_asm_avx512.h"
#include "gemm_epilogue_avx512.h"

namespace ffvo {
namespace gemm_detail {
namespace {

void panel(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const int8_t* w = reinterpret_cast<const int8_t*>(pan + kS8WeightOff);
  const uint8_t* a = static_cast<const uint8_t*>(g.a);
  const int64_t groups = k_pad4(g.k) / 4;
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  // 128 groups (512 k) of weights = 32 KiB: the block stays in L1 across row tiles.
  run_k_blocked<int32_t>(
      m0, m1, groups, 128,
      [&](int64_t m, int mr, int64_t qb, int64_t qc, int32_t* acc, bool first) {
        const uint8_t* rows[6];
        tile_rows(a + m * g.lda + 4 * qb, g.lda, mr, rows);
        tile_asm_u8s8(rows, reinterpret_cast<const uint8_t*>(w + qb * 256), qc, acc, first);
      },
      [&](int64_t m, int mr, int32_t* acc) { finish_s8_tile_avx512(g, pan, m, mr, n0, cols, acc); });
}

}  // namespace

bool gemm_kernels_vnni(WeightType t, GemmKernel* out) {
  if (t != WeightType::S8) return false;
  *out = {panel, "gemm_u8s8_s32_6x64c4_vnni", AKind::U8, 6};
  return true;
}

}  // namespace gemm_detail
}  // namespace ffvo
