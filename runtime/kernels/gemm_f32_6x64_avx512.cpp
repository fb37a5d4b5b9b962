// AVX-512 float GEMM: 6 rows × 64 columns (24 zmm accumulators, 4 weight vectors, one
// broadcast A element per row and k; the tiles are in gemm_asm_avx512.h). The weight panel may
// be stored as f32, f16 (F16C widening) or bf16 pairs (widened by a shift / mask: bf16 is the
// top half of an f32).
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

enum WKind { kF32 = 0, kF16 = 1, kBf16 = 2 };

// Odd K with bf16 pairs: the last k has no partner, and A has no element after it, so it is
// added here rather than by the pair loop.
void bf16w_last_k(const uint8_t* const (&rows)[6], int mr, int64_t k_last, const uint8_t* pair,
                  float* y) {
  for (int r = 0; r < mr; ++r) {
    const __m512 av = _mm512_set1_ps(reinterpret_cast<const float*>(rows[r])[k_last]);
    for (int j = 0; j < 4; ++j) {
      const __m512 b = _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_load_si512(pair + 64 * j), 16));
      _mm512_store_ps(y + r * 64 + 16 * j, _mm512_fmadd_ps(av, b, _mm512_load_ps(y + r * 64 + 16 * j)));
    }
  }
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
        const uint8_t* rows[6];
        tile_rows(a + m * g.lda + kb, g.lda * 4, mr, rows);
        const uint8_t* wb = wp + kb * step_bytes(KIND);
        if (KIND == kF32) {
          tile_asm_f32(rows, wb, kc, ym, first);
        } else if (KIND == kF16) {
          tile_asm_f16(rows, wb, kc, ym, first);
        } else {
          tile_asm_bf16w(rows, wb, kc / 2, ym, first);
          if (kc & 1) bf16w_last_k(rows, mr, kc - 1, wb + (kc / 2) * 256, ym);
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
