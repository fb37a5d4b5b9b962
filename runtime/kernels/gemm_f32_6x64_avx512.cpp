// AVX-512 float GEMM: 6 rows × 64 columns (24 zmm accumulators, 4 weight vectors, one
// broadcast A element per row and k). The weight panel may be stored as f32, f16 (F16C
// widening) or bf16 pairs (widened by a shift / mask: bf16 is the top half of an f32).
// GCC 12 warns inside its own AVX-512 intrinsic headers (the `__Y = __Y` idiom, GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include "gemm_epilogue_avx512.h"

namespace ffvo {
namespace gemm_detail {
namespace {

enum WKind { kF32 = 0, kF16 = 1, kBf16 = 2 };

template <int MR>
inline void fma_row_block(__m512 (&acc)[MR][4], const float* a, int64_t lda, int64_t kk,
                          const __m512 (&b)[4]) {
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r) {
    const __m512 av = _mm512_set1_ps(a[r * lda + kk]);
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) acc[r][j] = _mm512_fmadd_ps(av, b[j], acc[r][j]);
  }
}

// Accumulates k steps (from a and wp, both already offset to the K block) into y, which holds
// the partial sums of earlier K blocks unless `first`.
template <int MR, int KIND>
void tile(const float* a, int64_t lda, const uint8_t* wp, int64_t k, float* y, bool first) {
  __m512 acc[MR][4];
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) acc[r][j] = first ? _mm512_setzero_ps() : _mm512_load_ps(y + r * 64 + 16 * j);
  if (KIND == kF32) {
    const float* w = reinterpret_cast<const float*>(wp);
    for (int64_t kk = 0; kk < k; ++kk, w += 64) {
      const __m512 b[4] = {_mm512_load_ps(w), _mm512_load_ps(w + 16), _mm512_load_ps(w + 32),
                           _mm512_load_ps(w + 48)};
      fma_row_block<MR>(acc, a, lda, kk, b);
    }
  } else if (KIND == kF16) {
    const uint16_t* w = reinterpret_cast<const uint16_t*>(wp);
    for (int64_t kk = 0; kk < k; ++kk, w += 64) {
      const __m512 b[4] = {
          _mm512_cvtph_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(w))),
          _mm512_cvtph_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(w + 16))),
          _mm512_cvtph_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(w + 32))),
          _mm512_cvtph_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(w + 48)))};
      fma_row_block<MR>(acc, a, lda, kk, b);
    }
  } else {
    // Pairs: one 64-byte load holds 16 columns × (k even, k odd); even k sits in the low
    // 16 bits of each 32-bit lane.
    const __m512i* w = reinterpret_cast<const __m512i*>(wp);
    const __m512i hi_mask = _mm512_set1_epi32(int32_t(0xffff0000u));
    int64_t kk = 0;
    for (; kk + 1 < k; kk += 2, w += 4) {
      const __m512 be[4] = {
          _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_load_si512(w + 0), 16)),
          _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_load_si512(w + 1), 16)),
          _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_load_si512(w + 2), 16)),
          _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_load_si512(w + 3), 16))};
      fma_row_block<MR>(acc, a, lda, kk, be);
      const __m512 bo[4] = {
          _mm512_castsi512_ps(_mm512_and_si512(_mm512_load_si512(w + 0), hi_mask)),
          _mm512_castsi512_ps(_mm512_and_si512(_mm512_load_si512(w + 1), hi_mask)),
          _mm512_castsi512_ps(_mm512_and_si512(_mm512_load_si512(w + 2), hi_mask)),
          _mm512_castsi512_ps(_mm512_and_si512(_mm512_load_si512(w + 3), hi_mask))};
      fma_row_block<MR>(acc, a, lda, kk + 1, bo);
    }
    if (kk < k) {  // odd K: the last pair's second weight is padding, and A has no element there
      const __m512 be[4] = {
          _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_load_si512(w + 0), 16)),
          _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_load_si512(w + 1), 16)),
          _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_load_si512(w + 2), 16)),
          _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_load_si512(w + 3), 16))};
      fma_row_block<MR>(acc, a, lda, kk, be);
    }
  }
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) _mm512_store_ps(y + r * 64 + 16 * j, acc[r][j]);
}

// Bytes of one k step of the panel, per weight storage.
constexpr int64_t step_bytes(int kind) { return kind == kF32 ? 256 : 128; }

template <int KIND>
void panel(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const float* bias = reinterpret_cast<const float*>(pan + kFloatBiasOff);
  const uint8_t* wp = pan + kFloatWeightOff;
  const float* a = static_cast<const float*>(g.a);
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  // A weight block of 32 KiB (128 k of f32, 256 of f16 / bf16) stays in L1 across row tiles.
  const int64_t kc_block = KIND == kF32 ? 128 : 256;
  run_k_blocked<float>(
      m0, m1, g.k, kc_block,
      [&](int64_t m, int mr, int64_t kb, int64_t kc, float* ym, bool first) {
        const float* am = a + m * g.lda + kb;
        const uint8_t* wb = wp + kb * step_bytes(KIND);
        switch (mr) {
          case 6: tile<6, KIND>(am, g.lda, wb, kc, ym, first); break;
          case 5: tile<5, KIND>(am, g.lda, wb, kc, ym, first); break;
          case 4: tile<4, KIND>(am, g.lda, wb, kc, ym, first); break;
          case 3: tile<3, KIND>(am, g.lda, wb, kc, ym, first); break;
          case 2: tile<2, KIND>(am, g.lda, wb, kc, ym, first); break;
          default: tile<1, KIND>(am, g.lda, wb, kc, ym, first); break;
        }
      },
      [&](int64_t m, int mr, float* ym) { epilogue_tile_avx512(g, m, mr, n0, cols, bias, ym); });
}

}  // namespace

bool gemm_kernels_avx512(WeightType t, GemmKernel* out) {
  switch (t) {
    case WeightType::F32: *out = {panel<kF32>, "gemm_f32_f32_6x64_avx512", AKind::F32, 6}; return true;
    case WeightType::F16: *out = {panel<kF16>, "gemm_f32_f16w_6x64_avx512", AKind::F32, 6}; return true;
    case WeightType::BF16: *out = {panel<kBf16>, "gemm_f32_bf16w_6x64k2_avx512", AKind::F32, 6}; return true;
    case WeightType::S8: return gemm_kernel_u8s8_avx512(out);
  }
  return false;
}

}  // namespace gemm_detail
}  // namespace ffvo
