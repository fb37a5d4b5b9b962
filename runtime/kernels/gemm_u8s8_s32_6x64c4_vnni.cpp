// AVX512-VNNI int8 GEMM: u8 activations × s8 weights, int32 accumulation over the whole K.
// 6 rows × 64 columns = 24 zmm accumulators; per 4-byte k group, 4 weight loads (64 columns ×
// 4 k) and one 4-byte broadcast per row feed 24 vpdpbusd.
// GCC 12 warns inside its own AVX-512 intrinsic headers (the `__Y = __Y` idiom, GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include "gemm_epilogue_avx512.h"

namespace ffvo {
namespace gemm_detail {
namespace {

template <int MR>
void tile(const uint8_t* a, int64_t lda, const int8_t* w, int64_t groups, int32_t* out, bool first) {
  __m512i acc[MR][4];
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j)
      acc[r][j] = first ? _mm512_setzero_si512() : _mm512_load_si512(out + r * 64 + 16 * j);
  const __m512i* wv = reinterpret_cast<const __m512i*>(w);
  for (int64_t q = 0; q < groups; ++q, wv += 4) {
    const __m512i b0 = _mm512_load_si512(wv), b1 = _mm512_load_si512(wv + 1);
    const __m512i b2 = _mm512_load_si512(wv + 2), b3 = _mm512_load_si512(wv + 3);
#pragma GCC unroll 6
    for (int r = 0; r < MR; ++r) {
      int32_t a4;
      __builtin_memcpy(&a4, a + r * lda + 4 * q, 4);
      const __m512i av = _mm512_set1_epi32(a4);
      acc[r][0] = _mm512_dpbusd_epi32(acc[r][0], av, b0);
      acc[r][1] = _mm512_dpbusd_epi32(acc[r][1], av, b1);
      acc[r][2] = _mm512_dpbusd_epi32(acc[r][2], av, b2);
      acc[r][3] = _mm512_dpbusd_epi32(acc[r][3], av, b3);
    }
  }
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) _mm512_store_si512(out + r * 64 + 16 * j, acc[r][j]);
}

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
        const uint8_t* am = a + m * g.lda + 4 * qb;
        const int8_t* wb = w + qb * 256;
        switch (mr) {
          case 6: tile<6>(am, g.lda, wb, qc, acc, first); break;
          case 5: tile<5>(am, g.lda, wb, qc, acc, first); break;
          case 4: tile<4>(am, g.lda, wb, qc, acc, first); break;
          case 3: tile<3>(am, g.lda, wb, qc, acc, first); break;
          case 2: tile<2>(am, g.lda, wb, qc, acc, first); break;
          default: tile<1>(am, g.lda, wb, qc, acc, first); break;
        }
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
