// AVX2 int8 GEMM for narrow weights (every |w| <= 64, PackedLinear::s8_narrow()): vpmaddubsw
// multiplies u8 activations with s8 weights into int16 pair sums, vpmaddwd with ones widens
// them to int32, vpaddd accumulates. vpmaddubsw saturates when a pair sum leaves int16 (for
// u8 · s8: up to 2 · 255 · 128 = 65280), which is the silent error of other runtimes' AVX2 int8
// paths (spec/runtime.md §0.5); with |w| <= 64 a pair is at most 2 · 255 · 64 = 32640, so
// nothing saturates and the int32 sums are exactly those of the VNNI, AMX, madd16 and generic
// kernels. Weights that are not narrow take the madd16 kernel (gemm_f32_6x16_avx2.cpp), which
// widens to int16 first and runs at about half this rate.
//
// Tile: MR rows × 16 columns (2 ymm of 8 int32 columns, each int32 lane one column's group of 4
// k), the 64-column panel in four column blocks, K in L1-sized blocks (below); per k group 2 weight loads and MR broadcasts
// of 4 activation bytes feed 2·MR vpmaddubsw + 2·MR vpmaddwd, so the two vector multiply pipes
// of Zen 3 / Intel cores are the limit. The epilogue (zero-point correction, dequantization,
// bias, activation, residual) runs on the finished tile in registers.
#include <immintrin.h>

#include "gemm_epilogue_avx2.h"

namespace ffvo {
namespace gemm_detail {
namespace {

constexpr int kMr = 6;

// The finished 16-column block of MR rows (int32 sums in acc[r * 64 + 0..15]): zero-point
// correction, then either the corrected int32 (s32_out) or the dequantized floats into y.
template <int MR>
inline void finish16(const int32_t* acc, int cb, const int32_t* zero, const float* a_scale,
                     const int32_t* colsum, const float* wscale, int32_t* s32_out, float* y) {
  const __m256i cs0 = _mm256_load_si256(reinterpret_cast<const __m256i*>(colsum + cb * 16));
  const __m256i cs1 = _mm256_load_si256(reinterpret_cast<const __m256i*>(colsum + cb * 16 + 8));
  const __m256 ws0 = _mm256_load_ps(wscale + cb * 16), ws1 = _mm256_load_ps(wscale + cb * 16 + 8);
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r) {
    const __m256i z = _mm256_set1_epi32(zero[r]);
    const __m256i a0 = _mm256_load_si256(reinterpret_cast<const __m256i*>(acc + r * 64));
    const __m256i a1 = _mm256_load_si256(reinterpret_cast<const __m256i*>(acc + r * 64 + 8));
    const __m256i v0 = _mm256_sub_epi32(a0, _mm256_mullo_epi32(z, cs0));
    const __m256i v1 = _mm256_sub_epi32(a1, _mm256_mullo_epi32(z, cs1));
    if (s32_out) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(s32_out + r * 64 + cb * 16), v0);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(s32_out + r * 64 + cb * 16 + 8), v1);
    } else {
      const __m256 sa = _mm256_set1_ps(a_scale[r]);
      // (sa · ws) · acc, as the other kernels round it.
      _mm256_storeu_ps(y + r * 64 + cb * 16, _mm256_mul_ps(_mm256_cvtepi32_ps(v0), _mm256_mul_ps(sa, ws0)));
      _mm256_storeu_ps(y + r * 64 + cb * 16 + 8, _mm256_mul_ps(_mm256_cvtepi32_ps(v1), _mm256_mul_ps(sa, ws1)));
    }
  }
}

// Partial tiles (MR < 6): intrinsics (GCC keeps up to 10 accumulators in registers). Adds the
// sums over `groups` k groups to acc_out[r * 64 + 0..15].
template <int MR>
void sums16(const uint8_t* a, int64_t lda, const int8_t* wc, int64_t groups, int32_t* acc_out) {
  __m256i acc[MR][2];
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r) {
    acc[r][0] = _mm256_load_si256(reinterpret_cast<const __m256i*>(acc_out + r * 64));
    acc[r][1] = _mm256_load_si256(reinterpret_cast<const __m256i*>(acc_out + r * 64 + 8));
  }
  const __m256i ones = _mm256_set1_epi16(1);
  for (int64_t q = 0; q < groups; ++q, wc += 256) {
    const __m256i b0 = _mm256_load_si256(reinterpret_cast<const __m256i*>(wc));
    const __m256i b1 = _mm256_load_si256(reinterpret_cast<const __m256i*>(wc + 32));
#pragma GCC unroll 6
    for (int r = 0; r < MR; ++r) {
      int32_t a4;
      __builtin_memcpy(&a4, a + r * lda + 4 * q, 4);
      const __m256i av = _mm256_set1_epi32(a4);
      acc[r][0] = _mm256_add_epi32(acc[r][0], _mm256_madd_epi16(_mm256_maddubs_epi16(av, b0), ones));
      acc[r][1] = _mm256_add_epi32(acc[r][1], _mm256_madd_epi16(_mm256_maddubs_epi16(av, b1), ones));
    }
  }
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r) {
    _mm256_store_si256(reinterpret_cast<__m256i*>(acc_out + r * 64), acc[r][0]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(acc_out + r * 64 + 8), acc[r][1]);
  }
}

// Full 6-row tiles, adding to acc_out[r * 64 + 0..15] as sums16: inline assembly with fixed registers (GCC spilled 8 of the 12 accumulators
// of the intrinsics version to the stack, a load and a store per vpaddd). ymm0..11 = sums,
// ymm12 = the ones of vpmaddwd, ymm14 = 4 activation bytes broadcast, ymm13/15 = the two
// products in flight; the weights are memory operands (L1-resident in a K block).
#define FFVO_ROW(A, C0, C1)                                  \
  "vpbroadcastd " A ", %%ymm14\n\t"                         \
  "vpmaddubsw (%[w]), %%ymm14, %%ymm15\n\t"                 \
  "vpmaddubsw 32(%[w]), %%ymm14, %%ymm13\n\t"               \
  "vpmaddwd %%ymm12, %%ymm15, %%ymm15\n\t"                  \
  "vpmaddwd %%ymm12, %%ymm13, %%ymm13\n\t"                  \
  "vpaddd %%ymm15, %%ymm" #C0 ", %%ymm" #C0 "\n\t"          \
  "vpaddd %%ymm13, %%ymm" #C1 ", %%ymm" #C1 "\n\t"
#define FFVO_LOAD(R, OFF) "vmovdqa " #OFF "(%[out]), %%ymm" #R "\n\t"
#define FFVO_STORE(R, OFF) "vmovdqa %%ymm" #R ", " #OFF "(%[out])\n\t"

void sums16_6(const uint8_t* a, int64_t lda, const int8_t* wc, int64_t groups, int32_t* acc_out) {
  alignas(32) static const int16_t kOnes[16] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  const uint8_t* a3 = a + 3 * lda;
  __asm__ volatile(
      FFVO_LOAD(0, 0) FFVO_LOAD(1, 32) FFVO_LOAD(2, 256) FFVO_LOAD(3, 288)
      FFVO_LOAD(4, 512) FFVO_LOAD(5, 544) FFVO_LOAD(6, 768) FFVO_LOAD(7, 800)
      FFVO_LOAD(8, 1024) FFVO_LOAD(9, 1056) FFVO_LOAD(10, 1280) FFVO_LOAD(11, 1312)
      "vmovdqa (%[ones]), %%ymm12\n\t"
      "test %[n], %[n]\n\t"
      "jz 2f\n\t"
      ".p2align 5\n"
      "1:\n\t"
      "prefetcht0 2048(%[w])\n\t"
      FFVO_ROW("(%[a0])", 0, 1)
      FFVO_ROW("(%[a0],%[lda],1)", 2, 3)
      FFVO_ROW("(%[a0],%[lda],2)", 4, 5)
      FFVO_ROW("(%[a3])", 6, 7)
      FFVO_ROW("(%[a3],%[lda],1)", 8, 9)
      FFVO_ROW("(%[a3],%[lda],2)", 10, 11)
      "add $4, %[a0]\n\t"
      "add $4, %[a3]\n\t"
      "add $256, %[w]\n\t"
      "dec %[n]\n\t"
      "jnz 1b\n"
      "2:\n\t"
      FFVO_STORE(0, 0) FFVO_STORE(1, 32) FFVO_STORE(2, 256) FFVO_STORE(3, 288)
      FFVO_STORE(4, 512) FFVO_STORE(5, 544) FFVO_STORE(6, 768) FFVO_STORE(7, 800)
      FFVO_STORE(8, 1024) FFVO_STORE(9, 1056) FFVO_STORE(10, 1280) FFVO_STORE(11, 1312)
      : [a0] "+r"(a), [a3] "+r"(a3), [w] "+r"(wc), [n] "+r"(groups)
      : [lda] "r"(lda), [ones] "r"(kOnes), [out] "r"(acc_out)
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9",
        "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "xmm15", "cc", "memory");
}
#undef FFVO_ROW
#undef FFVO_LOAD
#undef FFVO_STORE

// K blocks of kBlockGroups groups: the block's 64-column weight slice (16 KiB) stays in L1 while
// every 6-row tile of the pass runs over it; the int32 partial sums of the pass wait in
// `part` (rows × 64). The sums are exact, so the blocking changes no bit of the result.
constexpr int64_t kBlockGroups = 64;

void panel(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const int32_t* colsum = reinterpret_cast<const int32_t*>(pan + kS8ColsumOff);
  const float* wscale = reinterpret_cast<const float*>(pan + kS8ScaleOff);
  const float* bias = reinterpret_cast<const float*>(pan + kS8BiasOff);
  const int8_t* w = reinterpret_cast<const int8_t*>(pan + kS8WeightOff);
  const uint8_t* a = static_cast<const uint8_t*>(g.a);
  const int64_t groups = k_pad4(g.k) / 4;
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  constexpr int64_t kPassRows = kTaskRowsMax / kMr * kMr;
  alignas(64) int32_t part[kPassRows * 64];
  alignas(64) int32_t s32_tile[kMr * 64];
  alignas(64) float y[kMr * 64];
  int32_t* s32 = g.s32 ? s32_tile : nullptr;
  for (int64_t p0 = m0; p0 < m1; p0 += kPassRows) {
    const int64_t p1 = m1 - p0 < kPassRows ? m1 : p0 + kPassRows;
    for (int64_t i = 0; i < (p1 - p0) * 64; ++i) part[i] = 0;
    for (int64_t q0 = 0; q0 < groups; q0 += kBlockGroups) {
      const int64_t nq = groups - q0 < kBlockGroups ? groups - q0 : kBlockGroups;
      const int8_t* wb = w + q0 * 256;
      for (int64_t m = p0; m < p1; m += kMr) {
        const int mr = p1 - m < kMr ? int(p1 - m) : kMr;
        const uint8_t* am = a + m * g.lda + q0 * 4;
        int32_t* pm = part + (m - p0) * 64;
        for (int cb = 0; cb < 4; ++cb) {
          const int8_t* wc = wb + cb * 64;
          int32_t* pc = pm + cb * 16;
          switch (mr) {
            case 6: sums16_6(am, g.lda, wc, nq, pc); break;
            case 5: sums16<5>(am, g.lda, wc, nq, pc); break;
            case 4: sums16<4>(am, g.lda, wc, nq, pc); break;
            case 3: sums16<3>(am, g.lda, wc, nq, pc); break;
            case 2: sums16<2>(am, g.lda, wc, nq, pc); break;
            default: sums16<1>(am, g.lda, wc, nq, pc); break;
          }
        }
      }
    }
    for (int64_t m = p0; m < p1; m += kMr) {
      const int mr = p1 - m < kMr ? int(p1 - m) : kMr;
      const int32_t* pm = part + (m - p0) * 64;
      const int32_t* zm = g.a_zero + m;
      const float* sm = g.a_scale + m;
      for (int cb = 0; cb < 4; ++cb) {
        switch (mr) {
          case 6: finish16<6>(pm + cb * 16, cb, zm, sm, colsum, wscale, s32, y); break;
          case 5: finish16<5>(pm + cb * 16, cb, zm, sm, colsum, wscale, s32, y); break;
          case 4: finish16<4>(pm + cb * 16, cb, zm, sm, colsum, wscale, s32, y); break;
          case 3: finish16<3>(pm + cb * 16, cb, zm, sm, colsum, wscale, s32, y); break;
          case 2: finish16<2>(pm + cb * 16, cb, zm, sm, colsum, wscale, s32, y); break;
          default: finish16<1>(pm + cb * 16, cb, zm, sm, colsum, wscale, s32, y); break;
        }
      }
      if (g.s32) {
        for (int r = 0; r < mr; ++r)
          for (int64_t j = 0; j < cols; ++j) g.s32[(m + r) * g.ld_s32 + n0 + j] = s32_tile[r * 64 + j];
      } else {
        epilogue_tile_avx2(g, m, mr, n0, cols, bias, y);
      }
    }
  }
}

}  // namespace

bool gemm_kernel_u8s8_narrow_avx2(GemmKernel* out) {
  *out = {panel, "gemm_u8s8_s32_6x16c4_avx2_maddubs", AKind::U8, kMr};
  return true;
}

}  // namespace gemm_detail
}  // namespace ffvo
