// AVX2 GEMM kernels: float weights (f32, f16 via F16C, bf16 pairs widened by shift / mask) as
// 6 rows × 16 columns (12 ymm accumulators), four column blocks per 64-column panel; and s8
// weights as 6 rows × 8 columns with int16 widening + vpmaddwd (no vpmaddubsw: its int16
// pair sums saturate for u8·s8, see gemm_u8s8_s32_6x32c4_avx512.cpp).
#include <immintrin.h>


#include "gemm_epilogue_avx2.h"
#include "isa_local.h"

namespace ffvo {
namespace gemm_detail {
namespace {

enum WKind { kF32 = 0, kF16 = 1, kBf16 = 2 };

// The f32 loop reads one 64-byte line of a 256-byte panel row per k step; Zen 3's stride
// prefetcher fell behind on it (the FMA loop alone runs at 85 % of peak, the GEMM at 50-60 %).
// An explicit prefetch 16 rows ahead: +5-10 points of peak on an AMD EPYC Zen 3
// (docs/perf_gemm.md, session 6).
constexpr int64_t kPrefetchRows = 16;

template <int MR>
inline void fma_rows(__m256 (&acc)[MR][2], const float* a, int64_t lda, int64_t kk, __m256 b0,
                     __m256 b1) {
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r) {
    const __m256 av = _mm256_broadcast_ss(a + r * lda + kk);
    acc[r][0] = _mm256_fmadd_ps(av, b0, acc[r][0]);
    acc[r][1] = _mm256_fmadd_ps(av, b1, acc[r][1]);
  }
}

// Columns cb*16 .. cb*16+15 of the panel.
template <int MR, int KIND>
void tile16(const float* a, int64_t lda, const uint8_t* wp, int64_t k, int cb, float* y) {
  __m256 acc[MR][2];
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r) acc[r][0] = acc[r][1] = _mm256_setzero_ps();
  if (KIND == kF32) {
    const float* w = reinterpret_cast<const float*>(wp) + cb * 16;
    for (int64_t kk = 0; kk < k; ++kk, w += 64) {
      _mm_prefetch(reinterpret_cast<const char*>(w + 64 * kPrefetchRows), _MM_HINT_T0);
      fma_rows<MR>(acc, a, lda, kk, _mm256_load_ps(w), _mm256_load_ps(w + 8));
    }
  } else if (KIND == kF16) {
    const uint16_t* w = reinterpret_cast<const uint16_t*>(wp) + cb * 16;
    for (int64_t kk = 0; kk < k; ++kk, w += 64) {
      _mm_prefetch(reinterpret_cast<const char*>(w + 64 * kPrefetchRows), _MM_HINT_T0);
      fma_rows<MR>(acc, a, lda, kk, _mm256_cvtph_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(w))),
                   _mm256_cvtph_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(w + 8))));
    }
  } else {
    const uint16_t* w = reinterpret_cast<const uint16_t*>(wp) + cb * 32;  // 16 cols × 2
    const __m256i hi = _mm256_set1_epi32(int32_t(0xffff0000u));
    int64_t kk = 0;
    for (; kk + 1 < k; kk += 2, w += 128) {
      _mm_prefetch(reinterpret_cast<const char*>(w + 128 * (kPrefetchRows / 2)), _MM_HINT_T0);
      const __m256i* wv = reinterpret_cast<const __m256i*>(w);
      fma_rows<MR>(acc, a, lda, kk, _mm256_castsi256_ps(_mm256_slli_epi32(_mm256_load_si256(wv), 16)),
                   _mm256_castsi256_ps(_mm256_slli_epi32(_mm256_load_si256(wv + 1), 16)));
      // The odd k's weights are loaded again (the mask takes them as a memory operand) rather than
      // kept: 12 accumulators + both raw pairs + two widened vectors + mask + broadcast are more
      // than 16 ymm registers, and GCC spilled accumulators on every step (38 % of the FMA peak on
      // an AMD EPYC Zen 3; 45-50 % -> 69-93 % on a Zen 5 capped at AVX2, docs/perf_gemm.md).
      // The empty asm stops it from merging the two loads into one register.
      asm volatile("" ::: "memory");
      fma_rows<MR>(acc, a, lda, kk + 1, _mm256_castsi256_ps(_mm256_and_si256(hi, _mm256_load_si256(wv))),
                   _mm256_castsi256_ps(_mm256_and_si256(hi, _mm256_load_si256(wv + 1))));
    }
    if (kk < k) {  // odd k: the last pair's second half is zero padding
      const __m256i* wv = reinterpret_cast<const __m256i*>(w);
      fma_rows<MR>(acc, a, lda, kk, _mm256_castsi256_ps(_mm256_slli_epi32(_mm256_load_si256(wv), 16)),
                   _mm256_castsi256_ps(_mm256_slli_epi32(_mm256_load_si256(wv + 1), 16)));
    }
  }
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r) {
    _mm256_storeu_ps(y + r * 64 + cb * 16, acc[r][0]);
    _mm256_storeu_ps(y + r * 64 + cb * 16 + 8, acc[r][1]);
  }
}

template <int MR, int KIND>
void tile_float(const float* a, int64_t lda, const uint8_t* wp, int64_t k, float* y) {
  for (int cb = 0; cb < 4; ++cb) tile16<MR, KIND>(a, lda, wp, k, cb, y);
}

template <int KIND>
void panel_float(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const float* bias = reinterpret_cast<const float*>(pan + kFloatBiasOff);
  const uint8_t* wp = pan + kFloatWeightOff;
  const float* a = static_cast<const float*>(g.a);
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  alignas(64) float y[6 * 64];
  for (int64_t m = m0; m < m1; m += 6) {
    const int mr = m1 - m < 6 ? int(m1 - m) : 6;
    const float* am = a + m * g.lda;
    switch (mr) {
      case 6: tile_float<6, KIND>(am, g.lda, wp, g.k, y); break;
      case 5: tile_float<5, KIND>(am, g.lda, wp, g.k, y); break;
      case 4: tile_float<4, KIND>(am, g.lda, wp, g.k, y); break;
      case 3: tile_float<3, KIND>(am, g.lda, wp, g.k, y); break;
      case 2: tile_float<2, KIND>(am, g.lda, wp, g.k, y); break;
      default: tile_float<1, KIND>(am, g.lda, wp, g.k, y); break;
    }
    epilogue_tile_avx2(g, m, mr, n0, cols, bias, y);
  }
}

// Columns cb*8 .. cb*8+7: 32 bytes (8 cols × 4 k) per k group. Each int32 lane holds half of
// a column's group (two products); hadd + permute put the halves together at the end. The
// activations come pre-widened to int16 (aw: MR rows of 4 * groups), so a row's 4 values are
// one 8-byte broadcast load instead of movd + pmovzx + broadcast: on Zen 3 the three ops per row
// and group outnumbered the vpmaddwd they fed.
template <int MR>
void tile8_s8(const int16_t* aw, int64_t ldw, const int8_t* w, int64_t groups, int cb, int32_t* out) {
  __m256i acc[MR][2];
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r) acc[r][0] = acc[r][1] = _mm256_setzero_si256();
  const int8_t* wc = w + cb * 32;
  // Each half of the group's 8 columns runs over all rows before the other: 12 accumulators +
  // the widened weights + a broadcast + the vpmaddwd result fit 16 ymm registers only with one
  // half's weights live at a time. With both halves live, GCC kept two accumulators on the
  // stack (a load and a store per group; 56-58 % of the vpmaddwd peak on a Zen 5 capped at
  // AVX2). The broadcasts are loaded again for the second half; the empty asm keeps GCC from
  // keeping them (and the first half's weights) in registers instead.
  for (int64_t q = 0; q < groups; ++q, wc += 256) {
    const __m128i* wq = reinterpret_cast<const __m128i*>(wc);
    const __m256i b0 = _mm256_cvtepi8_epi16(_mm_load_si128(wq));
#pragma GCC unroll 6
    for (int r = 0; r < MR; ++r) {
      long long a4;
      __builtin_memcpy(&a4, aw + r * ldw + 4 * q, 8);
      acc[r][0] = _mm256_add_epi32(acc[r][0], _mm256_madd_epi16(_mm256_set1_epi64x(a4), b0));
    }
    asm volatile("" ::: "memory");
    const __m256i b1 = _mm256_cvtepi8_epi16(_mm_load_si128(wq + 1));
#pragma GCC unroll 6
    for (int r = 0; r < MR; ++r) {
      long long a4;
      __builtin_memcpy(&a4, aw + r * ldw + 4 * q, 8);
      acc[r][1] = _mm256_add_epi32(acc[r][1], _mm256_madd_epi16(_mm256_set1_epi64x(a4), b1));
    }
  }
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r) {
    const __m256i s = _mm256_permute4x64_epi64(_mm256_hadd_epi32(acc[r][0], acc[r][1]), 0xd8);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + r * 64 + cb * 8), s);
  }
}

// Rows a[0 .. mr) (kp = 4 * groups bytes each, zero-padded past k as the packing requires) as
// int16 into aw (mr rows of kp).
inline void widen_rows(const uint8_t* a, int64_t lda, int mr, int64_t kp, int16_t* aw) {
  for (int r = 0; r < mr; ++r) {
    const uint8_t* src = a + r * lda;
    int16_t* dst = aw + r * kp;
    int64_t i = 0;
    for (; i + 16 <= kp; i += 16) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + i), _mm256_cvtepu8_epi16(x));
    }
    for (; i < kp; ++i) dst[i] = int16_t(src[i]);
  }
}

template <int MR>
void tile_s8(const int16_t* aw, int64_t ldw, const int8_t* w, int64_t groups, int32_t* out) {
  for (int cb = 0; cb < 8; ++cb) tile8_s8<MR>(aw, ldw, w, groups, cb, out);
}

void panel_s8(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const int32_t* colsum = reinterpret_cast<const int32_t*>(pan + kS8ColsumOff);
  const float* wscale = reinterpret_cast<const float*>(pan + kS8ScaleOff);
  const float* bias = reinterpret_cast<const float*>(pan + kS8BiasOff);
  const int8_t* w = reinterpret_cast<const int8_t*>(pan + kS8WeightOff);
  const uint8_t* a = static_cast<const uint8_t*>(g.a);
  const int64_t groups = k_pad4(g.k) / 4;
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  alignas(64) int32_t acc[6 * 64];
  alignas(64) float y[6 * 64];
  const int64_t kp = 4 * groups;
  isa_local::AlignedBuf wide;
  int16_t* aw = wide.get<int16_t>(size_t(6 * kp));
  for (int64_t m = m0; m < m1; m += 6) {
    const int mr = m1 - m < 6 ? int(m1 - m) : 6;
    widen_rows(a + m * g.lda, g.lda, mr, kp, aw);
    switch (mr) {
      case 6: tile_s8<6>(aw, kp, w, groups, acc); break;
      case 5: tile_s8<5>(aw, kp, w, groups, acc); break;
      case 4: tile_s8<4>(aw, kp, w, groups, acc); break;
      case 3: tile_s8<3>(aw, kp, w, groups, acc); break;
      case 2: tile_s8<2>(aw, kp, w, groups, acc); break;
      default: tile_s8<1>(aw, kp, w, groups, acc); break;
    }
    for (int r = 0; r < mr; ++r) {
      const int32_t zero = g.a_zero[m + r];
      const float sa = g.a_scale[m + r];
      for (int j = 0; j < 64; ++j) {
        const int32_t v = acc[r * 64 + j] - zero * colsum[j];
        if (g.s32) {
          if (j < cols) g.s32[(m + r) * g.ld_s32 + n0 + j] = v;
        } else {
          y[r * 64 + j] = float(v) * (sa * wscale[j]);
        }
      }
    }
    if (!g.s32) epilogue_tile_avx2(g, m, mr, n0, cols, bias, y);
  }
}

}  // namespace

bool gemm_kernels_avx2(WeightType t, GemmKernel* out) {
  switch (t) {
    case WeightType::F32: *out = {panel_float<kF32>, "gemm_f32_f32_6x16_avx2", AKind::F32, 6}; return true;
    case WeightType::F16: *out = {panel_float<kF16>, "gemm_f32_f16w_6x16_avx2", AKind::F32, 6}; return true;
    case WeightType::BF16: *out = {panel_float<kBf16>, "gemm_f32_bf16w_6x16k2_avx2", AKind::F32, 6}; return true;
    case WeightType::S8: *out = {panel_s8, "gemm_u8s8_s32_6x8c4_avx2_madd16", AKind::U8, 6}; return true;
  }
  return false;
}

}  // namespace gemm_detail
}  // namespace ffvo
