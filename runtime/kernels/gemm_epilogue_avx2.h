// AVX2 epilogue for the *_avx2 GEMM kernels (static: each file keeps its own copy).
#pragma once
#include <immintrin.h>

#include "ffvo/runtime/half.h"
#include "gemm_kernels.h"

namespace ffvo {
namespace gemm_detail {
namespace {

// exp(x) for x <= 0: 2^n · p(r), degree-7 Taylor on |r| <= ln2/2.
static inline __m256 exp_neg_avx2(__m256 x) {
  x = _mm256_max_ps(x, _mm256_set1_ps(-87.0f));
  const __m256 n = _mm256_round_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504088896341f)),
                                   _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256 r = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693145751953125f), x);
  r = _mm256_fnmadd_ps(n, _mm256_set1_ps(1.428606765330187e-06f), r);
  __m256 p = _mm256_set1_ps(1.0f / 5040.0f);
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 720.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 120.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 24.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 6.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(0.5f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f));
  const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(p, _mm256_castsi256_ps(e));
}

// Exact-erf GELU through erfc (same fit as the AVX-512 version).
static inline __m256 gelu_avx2(__m256 x) {
  const __m256 sign = _mm256_set1_ps(-0.0f);
  const __m256 z = _mm256_mul_ps(_mm256_andnot_ps(sign, x), _mm256_set1_ps(0.70710678118654752f));
  const __m256 t = _mm256_div_ps(_mm256_set1_ps(1.0f),
                                 _mm256_fmadd_ps(z, _mm256_set1_ps(0.5f), _mm256_set1_ps(1.0f)));
  __m256 p = _mm256_set1_ps(0.17087277f);
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(-0.82215223f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(1.48851587f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(-1.13520398f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(0.27886807f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(-0.18628806f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(0.09678418f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(0.37409196f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(1.00002368f));
  p = _mm256_fmadd_ps(p, t, _mm256_set1_ps(-1.26551223f));
  const __m256 e = _mm256_mul_ps(t, exp_neg_avx2(_mm256_fnmadd_ps(z, z, p)));  // erfc(z)
  const __m256 neg = _mm256_cmp_ps(x, _mm256_setzero_ps(), _CMP_LT_OQ);
  const __m256 f = _mm256_blendv_ps(_mm256_sub_ps(_mm256_set1_ps(2.0f), e), e, neg);
  return _mm256_mul_ps(_mm256_mul_ps(x, _mm256_set1_ps(0.5f)), f);
}

// Same contract as epilogue_tile_avx512 (y: rows × 64, finished dot products).
static inline void epilogue_tile_avx2(const GemmArgs& g, int64_t m0, int rows, int64_t n0,
                                      int64_t cols, const float* bias, float* y) {
  const Epilogue& ep = g.ep;
  for (int r = 0; r < rows; ++r) {
    const int64_t m = m0 + r;
    float* yr = y + r * 64;
    for (int64_t j = 0; j < cols; j += 8) {
      const int64_t left = cols - j < 8 ? cols - j : 8;
      const __m256i mask = _mm256_cmpgt_epi32(_mm256_set1_epi32(int(left)),
                                              _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
      __m256 v = _mm256_add_ps(_mm256_loadu_ps(yr + j), _mm256_loadu_ps(bias + j));
      if (ep.act == Activation::Gelu) v = gelu_avx2(v);
      else if (ep.act == Activation::Relu) v = _mm256_max_ps(v, _mm256_setzero_ps());
      if (ep.residual) {
        const __m256 res = _mm256_maskload_ps(ep.residual + m * ep.ld_residual + n0 + j, mask);
        v = ep.gamma ? _mm256_fmadd_ps(_mm256_maskload_ps(ep.gamma + n0 + j, mask), v, res)
                     : _mm256_add_ps(res, v);
      }
      if (g.c) _mm256_maskstore_ps(g.c + m * g.ldc + n0 + j, mask, v);
      _mm256_storeu_ps(yr + j, v);
    }
    if (ep.bf16_out) {
      uint16_t* o = ep.bf16_out + m * ep.ld_bf16 + n0;
      for (int64_t j = 0; j < cols; ++j) o[j] = f32_to_bf16(yr[j]);
    }
  }
}

}  // namespace
}  // namespace gemm_detail
}  // namespace ffvo
