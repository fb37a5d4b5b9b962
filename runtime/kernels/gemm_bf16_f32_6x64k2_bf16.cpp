// AVX512-BF16 GEMM: bf16 activations × bf16 weights with f32 accumulation (vdpbf16ps adds one
// k pair per instruction). 6 rows × 64 columns = 24 zmm accumulators; per k pair, 4 weight
// loads (64 columns × 2 k) and one 4-byte broadcast (2 bf16) per row.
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
  const float* bias = reinterpret_cast<const float*>(pan + kFloatBiasOff);
  const uint8_t* wp = pan + kFloatWeightOff;
  const uint16_t* a = static_cast<const uint16_t*>(g.a);
  const int64_t pairs = k_pad2(g.k) / 2;
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  // 128 pairs (256 k) of weights = 32 KiB: the block stays in L1 across row tiles.
  run_k_blocked<float>(
      m0, m1, pairs, 128,
      [&](int64_t m, int mr, int64_t pb, int64_t pc, float* y, bool first) {
        const uint8_t* rows[6];
        tile_rows(a + m * g.lda + 2 * pb, g.lda * 2, mr, rows);
        tile_asm_bf16dot(rows, wp + pb * 256, pc, y, first);
      },
      [&](int64_t m, int mr, float* y) { epilogue_tile_avx512(g, m, mr, n0, cols, bias, y); });
}

}  // namespace

// Rows of f32 activations to bf16 (round to nearest even), K zero-padded to even.
void to_bf16_rows_bf16(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                       uint16_t* dst, int64_t ld_dst) {
  for (int64_t m = m0; m < m1; ++m) {
    const float* xr = x + m * ld;
    uint16_t* o = dst + m * ld_dst;
    int64_t i = 0;
    for (; i + 32 <= k; i += 32) {
      const __m512bh v = _mm512_cvtne2ps_pbh(_mm512_loadu_ps(xr + i + 16), _mm512_loadu_ps(xr + i));
      _mm512_storeu_si512(o + i, (__m512i)v);
    }
    for (; i < k; i += 16) {
      const int64_t left = k - i;
      const __mmask16 mask = left >= 16 ? __mmask16(0xffff) : __mmask16((1u << left) - 1);
      const __m256bh v = _mm512_cvtneps_pbh(_mm512_maskz_loadu_ps(mask, xr + i));
      _mm256_mask_storeu_epi16(o + i, mask, (__m256i)v);
    }
    if (k & 1) o[k] = 0;
  }
}

bool gemm_kernels_bf16(WeightType t, GemmKernel* out) {
  if (t != WeightType::BF16) return false;
  *out = {panel, "gemm_bf16_f32_6x64k2_avx512bf16", AKind::BF16, 6};
  return true;
}

}  // namespace gemm_detail
}  // namespace ffvo
