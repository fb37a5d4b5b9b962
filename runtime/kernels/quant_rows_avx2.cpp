// Per-token u8 quantization with AVX2; the same bytes as quant_rows_generic.cpp (min/max are
// exact, each value takes one f32 multiply and a round-half-to-even conversion under the default
// MXCSR, and the saturating packs clamp to [0, 255]). Tails (k % 8) use masked loads.
#include <immintrin.h>

#include <math.h>

#include "gemm_kernels.h"

namespace ffvo {
namespace gemm_detail {

namespace {

inline __m256i tail_mask(int64_t r) {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(int(r)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

// Horizontal min / max; lanes hold the generic kernel's x < lo ? x : lo (resp. >) results.
inline float hmin(__m256 v) {
  __m128 m = _mm_min_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  m = _mm_min_ps(m, _mm_movehl_ps(m, m));
  m = _mm_min_ss(m, _mm_shuffle_ps(m, m, 1));
  return _mm_cvtss_f32(m);
}
inline float hmax(__m256 v) {
  __m128 m = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  m = _mm_max_ps(m, _mm_movehl_ps(m, m));
  m = _mm_max_ss(m, _mm_shuffle_ps(m, m, 1));
  return _mm_cvtss_f32(m);
}

inline __m128i quant8(__m256 x, __m256 vinv, __m256i vz) {
  const __m256i i = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(x, vinv)), vz);
  const __m128i w = _mm_packs_epi32(_mm256_castsi256_si128(i), _mm256_extracti128_si256(i, 1));
  return _mm_packus_epi16(w, w);
}

}  // namespace

void quant_rows_avx2(const float* x, int64_t ld, int64_t m0, int64_t m1, int64_t k,
                     const QuantizedRows* out) {
  const int64_t kp = quant_k_padded(k);
  const __m256i perm = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
  for (int64_t m = m0; m < m1; ++m) {
    const float* xr = x + m * ld;
    __m256 lo0 = _mm256_setzero_ps(), hi0 = _mm256_setzero_ps();
    __m256 lo1 = _mm256_setzero_ps(), hi1 = _mm256_setzero_ps();
    int64_t i = 0;
    for (; i + 16 <= k; i += 16) {
      const __m256 v0 = _mm256_loadu_ps(xr + i), v1 = _mm256_loadu_ps(xr + i + 8);
      lo0 = _mm256_min_ps(v0, lo0);
      hi0 = _mm256_max_ps(v0, hi0);
      lo1 = _mm256_min_ps(v1, lo1);
      hi1 = _mm256_max_ps(v1, hi1);
    }
    for (; i < k; i += 8) {
      const __m256 v = _mm256_maskload_ps(xr + i, tail_mask(k - i));  // masked lanes read 0
      lo0 = _mm256_min_ps(v, lo0);
      hi0 = _mm256_max_ps(v, hi0);
    }
    const float lo = hmin(_mm256_min_ps(lo0, lo1)), hi = hmax(_mm256_max_ps(hi0, hi1));
    const float scale = hi > lo ? (hi - lo) / 255.0f : 1.0f;
    const float inv = 1.0f / scale;
    float zf = nearbyintf(-lo * inv);
    zf = zf < 0.0f ? 0.0f : (zf > 255.0f ? 255.0f : zf);
    const int32_t zero = int32_t(zf);
    const __m256 vinv = _mm256_set1_ps(inv);
    const __m256i vz = _mm256_set1_epi32(zero);
    uint8_t* q = out->q + m * out->ld;
    for (i = 0; i + 32 <= k; i += 32) {
      const __m256i i0 = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(xr + i), vinv)), vz);
      const __m256i i1 = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(xr + i + 8), vinv)), vz);
      const __m256i i2 = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(xr + i + 16), vinv)), vz);
      const __m256i i3 = _mm256_add_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(xr + i + 24), vinv)), vz);
      const __m256i b = _mm256_packus_epi16(_mm256_packs_epi32(i0, i1), _mm256_packs_epi32(i2, i3));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(q + i), _mm256_permutevar8x32_epi32(b, perm));
    }
    for (; i + 8 <= k; i += 8)
      _mm_storel_epi64(reinterpret_cast<__m128i*>(q + i), quant8(_mm256_loadu_ps(xr + i), vinv, vz));
    if (i < k) {
      alignas(16) uint8_t b[16];
      _mm_store_si128(reinterpret_cast<__m128i*>(b),
                      quant8(_mm256_maskload_ps(xr + i, tail_mask(k - i)), vinv, vz));
      for (int64_t t = 0; i + t < k; ++t) q[i + t] = b[t];
    }
    for (i = k; i < kp; ++i) q[i] = uint8_t(zero);
    out->scale[m] = scale;
    out->zero[m] = zero;
  }
}

}  // namespace gemm_detail
}  // namespace ffvo
