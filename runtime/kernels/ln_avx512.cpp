// AVX-512 LayerNorm and per-token quantization rows. Same two-pass statistics as the generic
// rows (mean, then squared deviations) with 16 f32 lane accumulators; the quantization applies
// the rule of ops.h (multiply by the f32 reciprocal, round half to even via roundscale).
#include "vmath_avx512.h"  // first: it sets the diagnostics for the intrinsics

#include <math.h>

#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

namespace {

// LayerNorm of one row; with `range` it also returns min/max of the written values (so the
// fused quantization needs no separate min/max pass).
inline void layer_norm_row(const float* x, float* y, int64_t n, const float* gamma,
                           const float* beta, float eps, float* range) {
  __m512 acc0 = _mm512_setzero_ps(), acc1 = _mm512_setzero_ps();
  int64_t j = 0;
  for (; j + 32 <= n; j += 32) {
    acc0 = _mm512_add_ps(acc0, _mm512_loadu_ps(x + j));
    acc1 = _mm512_add_ps(acc1, _mm512_loadu_ps(x + j + 16));
  }
  for (; j < n; j += 16) {
    acc0 = _mm512_add_ps(acc0, _mm512_maskz_loadu_ps(v512::head_mask(n - j), x + j));
  }
  const float mean = v512::hsum(_mm512_add_ps(acc0, acc1)) / float(n);
  const __m512 vmean = _mm512_set1_ps(mean);
  acc0 = _mm512_setzero_ps();
  acc1 = _mm512_setzero_ps();
  for (j = 0; j + 32 <= n; j += 32) {
    __m512 d0 = _mm512_sub_ps(_mm512_loadu_ps(x + j), vmean);
    __m512 d1 = _mm512_sub_ps(_mm512_loadu_ps(x + j + 16), vmean);
    acc0 = _mm512_fmadd_ps(d0, d0, acc0);
    acc1 = _mm512_fmadd_ps(d1, d1, acc1);
  }
  for (; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    __m512 d = _mm512_maskz_sub_ps(m, _mm512_maskz_loadu_ps(m, x + j), vmean);
    acc0 = _mm512_fmadd_ps(d, d, acc0);
  }
  const float var = v512::hsum(_mm512_add_ps(acc0, acc1)) / float(n);
  const __m512 vrstd = _mm512_set1_ps(float(1.0 / sqrt(double(var) + double(eps))));
  __m512 vlo = _mm512_setzero_ps(), vhi = _mm512_setzero_ps();
  for (j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    __m512 v = _mm512_mul_ps(_mm512_sub_ps(_mm512_maskz_loadu_ps(m, x + j), vmean), vrstd);
    if (gamma) v = _mm512_mul_ps(v, _mm512_maskz_loadu_ps(m, gamma + j));
    if (beta) v = _mm512_add_ps(v, _mm512_maskz_loadu_ps(m, beta + j));
    _mm512_mask_storeu_ps(y + j, m, v);
    if (range) {
      vlo = _mm512_mask_min_ps(vlo, m, vlo, v);
      vhi = _mm512_mask_max_ps(vhi, m, vhi, v);
    }
  }
  if (range) {
    range[0] = _mm512_reduce_min_ps(vlo);
    range[1] = v512::hmax(vhi);
  }
}

// Quantizes x with the row's min/max already known (rule in ops.h).
inline void quantize_row(const float* x, int64_t n, int64_t k_padded, float lo, float hi,
                         uint8_t* q, float* scale, int32_t* zero) {
  float s, inv;
  int32_t z;
  quant_params(lo, hi, &s, &inv, &z);
  const __m512 vinv = _mm512_set1_ps(inv), vz = _mm512_set1_ps(float(z));
  const __m512 v0 = _mm512_setzero_ps(), v255 = _mm512_set1_ps(255.0f);
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    __m512 v = _mm512_mul_ps(_mm512_maskz_loadu_ps(m, x + j), vinv);
    v = _mm512_add_ps(_mm512_roundscale_ps(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC), vz);
    v = _mm512_min_ps(_mm512_max_ps(v, v0), v255);
    _mm_mask_storeu_epi8(q + j, m, _mm512_cvtepi32_epi8(_mm512_cvtps_epi32(v)));
  }
  for (int64_t j = n; j < k_padded; ++j) q[j] = uint8_t(z);
  *scale = s;
  *zero = z;
}

}  // namespace

void layer_norm_avx512(const float* x, float* y, int64_t n, const float* gamma, const float* beta,
                       float eps) {
  layer_norm_row(x, y, n, gamma, beta, eps, nullptr);
}

void quantize_avx512(const float* x, int64_t n, int64_t k_padded, uint8_t* q, float* scale,
                     int32_t* zero) {
  __m512 vlo = _mm512_setzero_ps(), vhi = _mm512_setzero_ps();
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = v512::head_mask(n - j);
    const __m512 v = _mm512_maskz_loadu_ps(m, x + j);  // masked lanes are 0: harmless here
    vlo = _mm512_min_ps(vlo, v);
    vhi = _mm512_max_ps(vhi, v);
  }
  quantize_row(x, n, k_padded, _mm512_reduce_min_ps(vlo), v512::hmax(vhi), q, scale, zero);
}

void layer_norm_quantize_avx512(const float* x, int64_t n, int64_t k_padded, const float* gamma,
                                const float* beta, float eps, float* tmp, uint8_t* q,
                                float* scale, int32_t* zero) {
  // The normalised row stays in L1 (tmp, <= 16 KiB for d = 4096) between the two passes; its
  // min/max come out of the LayerNorm pass.
  float range[2];
  layer_norm_row(x, tmp, n, gamma, beta, eps, range);
  quantize_row(tmp, n, k_padded, range[0], range[1], q, scale, zero);
}

}  // namespace kern
}  // namespace ffvo
