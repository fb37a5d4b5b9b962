// Internal: per-token u8 quantization with AVX2, shared by quant_rows_avx2.cpp and the quantize
// / fused LayerNorm -> quantize kernels of ln_avx2.cpp. The same bytes as the generic kernels
// (quant_rows_generic.cpp, ln_generic.cpp): min/max are exact, each value takes one f32
// multiply and a round-half-to-even conversion (cvtps_epi32 under the default MXCSR, as
// nearbyint), and the saturating packs clamp to [0, 255]. Tails (n % 8) use masked loads.
// Include only from files compiled with AVX2 flags; everything static inline (isa_local.h).
#pragma once
#include "rows_avx2.h"

namespace ffvo {
namespace v256 {

// *lo / *hi = min / max of x[0..n) and 0 (the quantization rule's lo <= 0 <= hi).
static inline void quant_range(const float* x, int64_t n, float* lo, float* hi) {
  __m256 lo0 = _mm256_setzero_ps(), hi0 = _mm256_setzero_ps();
  __m256 lo1 = _mm256_setzero_ps(), hi1 = _mm256_setzero_ps();
  int64_t j = 0;
  for (; j + 16 <= n; j += 16) {
    const __m256 v0 = _mm256_loadu_ps(x + j), v1 = _mm256_loadu_ps(x + j + 8);
    lo0 = _mm256_min_ps(v0, lo0);
    hi0 = _mm256_max_ps(v0, hi0);
    lo1 = _mm256_min_ps(v1, lo1);
    hi1 = _mm256_max_ps(v1, hi1);
  }
  for (; j < n; j += 8) {
    const __m256 v = _mm256_maskload_ps(x + j, tail_mask(n - j));  // masked lanes read 0
    lo0 = _mm256_min_ps(v, lo0);
    hi0 = _mm256_max_ps(v, hi0);
  }
  *lo = hmin(_mm256_min_ps(lo0, lo1));
  *hi = hmax(_mm256_max_ps(hi0, hi1));
}

// 8 values -> 8 bytes: round(x * inv) + zero, clamped to [0, 255] by the saturating packs.
static inline __m128i quant8(__m256 x, __m256 vinv, __m256i vz) {
  const __m256i i = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(x, vinv)), vz);
  const __m128i w = _mm_packs_epi32(_mm256_castsi256_si128(i), _mm256_extracti128_si256(i, 1));
  return _mm_packus_epi16(w, w);
}

// q[0..n) = x quantized with the reciprocal scale inv and the zero point; q[n..k_padded) = zero.
static inline void quant_bytes(const float* x, int64_t n, int64_t k_padded, float inv,
                               int32_t zero, uint8_t* q) {
  const __m256 vinv = _mm256_set1_ps(inv);
  const __m256i vz = _mm256_set1_epi32(zero);
  const __m256i perm = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
  int64_t j = 0;
  for (; j + 32 <= n; j += 32) {
    const __m256i i0 = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(x + j), vinv)), vz);
    const __m256i i1 = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(x + j + 8), vinv)), vz);
    const __m256i i2 = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(x + j + 16), vinv)), vz);
    const __m256i i3 = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(x + j + 24), vinv)), vz);
    // packs/packus work per 128-bit lane; the permute puts the 4-byte groups back in order.
    const __m256i b = _mm256_packus_epi16(_mm256_packs_epi32(i0, i1), _mm256_packs_epi32(i2, i3));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(q + j), _mm256_permutevar8x32_epi32(b, perm));
  }
  for (; j + 8 <= n; j += 8) {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(q + j), quant8(_mm256_loadu_ps(x + j), vinv, vz));
  }
  if (j < n) {
    alignas(16) uint8_t b[16];
    _mm_store_si128(reinterpret_cast<__m128i*>(b),
                    quant8(_mm256_maskload_ps(x + j, tail_mask(n - j)), vinv, vz));
    for (int64_t t = 0; j + t < n; ++t) q[j + t] = b[t];
  }
  for (j = n; j < k_padded; ++j) q[j] = uint8_t(zero);
}

}  // namespace v256
}  // namespace ffvo
