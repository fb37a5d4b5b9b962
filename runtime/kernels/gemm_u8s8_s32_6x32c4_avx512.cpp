// AVX-512 int8 GEMM without VNNI. vpmaddubsw would add two u8·s8 products in saturating int16
// (255·127·2 > 32767: silently wrong results, oneDNN #476); instead both operands are widened
// to int16 and vpmaddwd adds pairs into int32, which cannot overflow (2·255·128 < 2^31).
// Each int32 lane then holds half of a column's 4-k group; the halves are added at the end.
// 6 rows × 32 columns per pass (24 accumulators), two passes per 64-column panel.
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
void half_tile(const uint8_t* a, int64_t lda, const int8_t* w, int64_t groups, int32_t* out) {
  __m512i acc[MR][4];  // [r][0]: cols 0-7 (2 lanes each), [1]: 8-15, [2]: 16-23, [3]: 24-31
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) acc[r][j] = _mm512_setzero_si512();
  for (int64_t q = 0; q < groups; ++q) {
    const __m512i v0 = _mm512_load_si512(w + q * 256), v1 = _mm512_load_si512(w + q * 256 + 64);
    const __m512i b0 = _mm512_cvtepi8_epi16(_mm512_castsi512_si256(v0));
    const __m512i b1 = _mm512_cvtepi8_epi16(_mm512_extracti64x4_epi64(v0, 1));
    const __m512i b2 = _mm512_cvtepi8_epi16(_mm512_castsi512_si256(v1));
    const __m512i b3 = _mm512_cvtepi8_epi16(_mm512_extracti64x4_epi64(v1, 1));
#pragma GCC unroll 6
    for (int r = 0; r < MR; ++r) {
      int32_t a4;
      __builtin_memcpy(&a4, a + r * lda + 4 * q, 4);
      const __m512i av = _mm512_broadcastq_epi64(_mm_cvtepu8_epi16(_mm_cvtsi32_si128(a4)));
      acc[r][0] = _mm512_add_epi32(acc[r][0], _mm512_madd_epi16(av, b0));
      acc[r][1] = _mm512_add_epi32(acc[r][1], _mm512_madd_epi16(av, b1));
      acc[r][2] = _mm512_add_epi32(acc[r][2], _mm512_madd_epi16(av, b2));
      acc[r][3] = _mm512_add_epi32(acc[r][3], _mm512_madd_epi16(av, b3));
    }
  }
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 2
    for (int h = 0; h < 2; ++h) {
      const __m512i lo = acc[r][2 * h], hi = acc[r][2 * h + 1];
      const __m512i s = _mm512_add_epi32(_mm512_permutex2var_epi32(lo, even, hi),
                                         _mm512_permutex2var_epi32(lo, odd, hi));
      _mm512_store_si512(out + r * 64 + 16 * h, s);
    }
}

template <int MR>
void tile(const uint8_t* a, int64_t lda, const int8_t* w, int64_t groups, int32_t* out) {
  half_tile<MR>(a, lda, w, groups, out);             // columns 0-31: bytes 0-127 of a group
  half_tile<MR>(a, lda, w + 128, groups, out + 32);  // columns 32-63
}

void panel(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const int8_t* w = reinterpret_cast<const int8_t*>(pan + kS8WeightOff);
  const uint8_t* a = static_cast<const uint8_t*>(g.a);
  const int64_t groups = k_pad4(g.k) / 4;
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  alignas(64) int32_t acc[6 * 64];
  for (int64_t m = m0; m < m1; m += 6) {
    const int mr = m1 - m < 6 ? int(m1 - m) : 6;
    const uint8_t* am = a + m * g.lda;
    switch (mr) {
      case 6: tile<6>(am, g.lda, w, groups, acc); break;
      case 5: tile<5>(am, g.lda, w, groups, acc); break;
      case 4: tile<4>(am, g.lda, w, groups, acc); break;
      case 3: tile<3>(am, g.lda, w, groups, acc); break;
      case 2: tile<2>(am, g.lda, w, groups, acc); break;
      default: tile<1>(am, g.lda, w, groups, acc); break;
    }
    finish_s8_tile_avx512(g, pan, m, mr, n0, cols, acc);
  }
}

}  // namespace

bool gemm_kernel_u8s8_avx512(GemmKernel* out) {
  *out = {panel, "gemm_u8s8_s32_6x32c4_avx512_madd16", AKind::U8, 6};
  return true;
}

}  // namespace gemm_detail
}  // namespace ffvo
