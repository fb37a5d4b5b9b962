// Internal: lane helpers of the AVX2 row kernels (ln_avx2.cpp, quant_rows_avx2.cpp,
// softmax_avx2.cpp, gelu_avx2.cpp). Include only from files compiled with AVX2 flags;
// everything static inline, so each translation unit has its own copy (isa_local.h).
#pragma once
#include <immintrin.h>
#include <stdint.h>

namespace ffvo {
namespace v256 {

// Lane mask of the first r (0..8) lanes.
static inline __m256i tail_mask(int64_t r) {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(int(r)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

// Horizontal min / max; with lanes that hold the generic kernels' x < lo ? x : lo (resp. >)
// results, the generic kernels' order of comparisons.
static inline float hmin(__m256 v) {
  __m128 m = _mm_min_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  m = _mm_min_ps(m, _mm_movehl_ps(m, m));
  m = _mm_min_ss(m, _mm_shuffle_ps(m, m, 1));
  return _mm_cvtss_f32(m);
}
static inline float hmax(__m256 v) {
  __m128 m = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  m = _mm_max_ps(m, _mm_movehl_ps(m, m));
  m = _mm_max_ss(m, _mm_shuffle_ps(m, m, 1));
  return _mm_cvtss_f32(m);
}

// Sum of the 8 lanes, in double.
static inline double hsum_d(__m256 v) {
  const __m256d s = _mm256_add_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(v)),
                                  _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1)));
  const __m128d h = _mm_add_pd(_mm256_castpd256_pd128(s), _mm256_extractf128_pd(s, 1));
  return _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)));
}

}  // namespace v256
}  // namespace ffvo
