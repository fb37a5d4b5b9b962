// AVX-512 epilogue shared by the *_avx512, *_vnni and *_bf16 GEMM kernel files. Everything is
// `static` so that each translation unit keeps its own copy, compiled with its own flags (an
// inline function with external linkage could be merged across files built for other ISAs).
#pragma once
// GCC 12 warns inside its own AVX-512 intrinsic headers (the `__Y = __Y` idiom, GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include "gemm_kernels.h"
#include "vmath_avx512.h"

namespace ffvo {
namespace gemm_detail {
namespace {

// GELU is the one of vmath_avx512.h (exact-erf form through erfc in the negative tail), so the
// GEMM epilogue and the standalone GELU kernel give the same values.
static inline __m512 gelu_avx512(__m512 x) { return ::ffvo::v512::gelu_ps(x); }

// Round to bf16, nearest-even (NaN inputs are not expected on this path).
static inline __m256i to_bf16_avx512(__m512 v) {
  __m512i u = _mm512_castps_si512(v);
  const __m512i lsb = _mm512_and_si512(_mm512_srli_epi32(u, 16), _mm512_set1_epi32(1));
  u = _mm512_add_epi32(u, _mm512_add_epi32(lsb, _mm512_set1_epi32(0x7fff)));
  return _mm512_cvtepi32_epi16(_mm512_srli_epi32(u, 16));
}

// y: `rows` rows of 64 finished dot products (dequantized), row stride 64, for output rows
// m0.. and columns n0 .. n0+cols (cols <= 64). bias: the panel's 64 biases.
static inline void epilogue_tile_avx512(const GemmArgs& g, int64_t m0, int rows, int64_t n0,
                                        int64_t cols, const float* bias, const float* y) {
  const Epilogue& ep = g.ep;
  for (int r = 0; r < rows; ++r) {
    const int64_t m = m0 + r;
    for (int64_t j = 0; j < cols; j += 16) {
      const int64_t left = cols - j;
      const __mmask16 mask = left >= 16 ? __mmask16(0xffff) : __mmask16((1u << left) - 1);
      __m512 v = _mm512_add_ps(_mm512_loadu_ps(y + r * 64 + j), _mm512_loadu_ps(bias + j));
      if (ep.act == Activation::Gelu) v = gelu_avx512(v);
      else if (ep.act == Activation::Relu) v = _mm512_max_ps(v, _mm512_setzero_ps());
      if (ep.residual) {
        const __m512 res = _mm512_maskz_loadu_ps(mask, ep.residual + m * ep.ld_residual + n0 + j);
        v = ep.gamma ? _mm512_fmadd_ps(_mm512_maskz_loadu_ps(mask, ep.gamma + n0 + j), v, res)
                     : _mm512_add_ps(res, v);
      }
      if (g.c) _mm512_mask_storeu_ps(g.c + m * g.ldc + n0 + j, mask, v);
      if (ep.bf16_out)
        _mm256_mask_storeu_epi16(ep.bf16_out + m * ep.ld_bf16 + n0 + j, mask, to_bf16_avx512(v));
    }
  }
}

// The K-blocked loop shared by the AVX-512 kernels. K is walked in blocks of kc_block steps
// (a step is one k, one bf16 pair or one 4-byte int8 group); within a block every 6-row tile
// of the task passes over the same weight block (sized to stay in L1), and the partial sums
// wait in acc (exact, so blocking does not change any result bit). tile(m, mr, step0, steps,
// acc_rows, first) accumulates; finish(m, mr, acc_rows) runs after the last block.
template <class T, class Tile, class Finish>
static inline void run_k_blocked(int64_t m0, int64_t m1, int64_t k_steps, int64_t kc_block,
                                 Tile tile, Finish finish) {
  alignas(64) T acc[(kTaskRowsMax + 6) * 64];  // + 6: a short last tile computes 6 rows
  for (int64_t r0 = m0; r0 < m1; r0 += kTaskRowsMax) {
    const int64_t r1 = r0 + kTaskRowsMax < m1 ? r0 + kTaskRowsMax : m1;
    for (int64_t kb = 0; kb < k_steps; kb += kc_block) {
      const int64_t kc = k_steps - kb < kc_block ? k_steps - kb : kc_block;
      for (int64_t m = r0; m < r1; m += 6) {
        const int mr = r1 - m < 6 ? int(r1 - m) : 6;
        T* am = acc + (m - r0) * 64;
        tile(m, mr, kb, kc, am, kb == 0);
        if (kb + kc == k_steps) finish(m, mr, am);
      }
    }
  }
}

// S8 tile finish: acc holds `rows` rows × 64 raw int32 sums Σ q·w (row stride 64). Applies the
// zero-point correction (exact int32), then either stores the corrected accumulators (test
// hook) or dequantizes once per output and runs the float epilogue.
static inline void finish_s8_tile_avx512(const GemmArgs& g, const uint8_t* panel, int64_t m0,
                                         int rows, int64_t n0, int64_t cols, int32_t* acc) {
  const int32_t* colsum = reinterpret_cast<const int32_t*>(panel + kS8ColsumOff);
  const float* wscale = reinterpret_cast<const float*>(panel + kS8ScaleOff);
  const float* bias = reinterpret_cast<const float*>(panel + kS8BiasOff);
  alignas(64) float y[6 * 64];
  for (int r = 0; r < rows; ++r) {
    const __m512i zero = _mm512_set1_epi32(g.a_zero[m0 + r]);
    const __m512 sa = _mm512_set1_ps(g.a_scale[m0 + r]);
    for (int j = 0; j < 64; j += 16) {
      __m512i v = _mm512_load_si512(acc + r * 64 + j);
      v = _mm512_sub_epi32(v, _mm512_mullo_epi32(zero, _mm512_load_si512(colsum + j)));
      if (g.s32) {
        _mm512_store_si512(acc + r * 64 + j, v);
      } else {
        const __m512 s = _mm512_mul_ps(sa, _mm512_load_ps(wscale + j));
        _mm512_store_ps(y + r * 64 + j, _mm512_mul_ps(_mm512_cvtepi32_ps(v), s));
      }
    }
    if (g.s32) {
      int32_t* o = g.s32 + (m0 + r) * g.ld_s32 + n0;
      for (int64_t j = 0; j < cols; ++j) o[j] = acc[r * 64 + j];
    }
  }
  if (!g.s32) epilogue_tile_avx512(g, m0, rows, n0, cols, bias, y);
}

}  // namespace
}  // namespace gemm_detail
}  // namespace ffvo
