// AVX2 + FMA LayerNorm, per-token quantization and the residual / ReLU rows. The same two-pass
// statistics as the other levels (mean, then squared deviations; 64 f32 lane accumulators, the
// lanes summed in double); the quantization applies the rule of ops.h (multiply by the f32
// reciprocal from quant_params, round half to even) and gives the generic kernel's bytes.
//
// The fused LayerNorm -> quantize reads its row from memory once: the variance, the normalised
// row (into tmp, with its min/max) and the quantization then run on the L1-resident row, while
// the rows after it are prefetched (see pass 3 of layer_norm_row).
// Tails (n % 8) use masked loads / stores, so any n >= 1 works.
#include "vmath_avx2.h"

#include <math.h>

#include "quant_avx2.h"
#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

namespace {

using v256::hmax;
using v256::hmin;
using v256::hsum_d;
using v256::tail_mask;

// Prefetches the line `ahead` floats after p (an address, not a pointer into the array: it may
// lie past the buffer).
inline void prefetch(const float* p, int64_t ahead) {
  _mm_prefetch(reinterpret_cast<const char*>(reinterpret_cast<uintptr_t>(p) + uintptr_t(ahead) * 4),
               _MM_HINT_T0);
}

inline __m256 sum8(__m256 a0, __m256 a1, __m256 a2, __m256 a3, __m256 a4, __m256 a5, __m256 a6,
                   __m256 a7) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(a0, a1), _mm256_add_ps(a2, a3)),
                       _mm256_add_ps(_mm256_add_ps(a4, a5), _mm256_add_ps(a6, a7)));
}

// acc + (x[0..8) - mean)^2.
inline __m256 sq_dev(const float* x, __m256 vmean, __m256 acc) {
  const __m256 d = _mm256_sub_ps(_mm256_loadu_ps(x), vmean);
  return _mm256_fmadd_ps(d, d, acc);
}

// (x - mean) * rstd [* gamma] [+ beta] for 8 lanes at column j.
inline __m256 ln_value(__m256 x, __m256 vmean, __m256 vrstd, const float* gamma,
                       const float* beta, int64_t j, __m256i m, bool full) {
  __m256 v = _mm256_mul_ps(_mm256_sub_ps(x, vmean), vrstd);
  if (gamma && beta) {
    const __m256 g = full ? _mm256_loadu_ps(gamma + j) : _mm256_maskload_ps(gamma + j, m);
    const __m256 b = full ? _mm256_loadu_ps(beta + j) : _mm256_maskload_ps(beta + j, m);
    v = _mm256_fmadd_ps(v, g, b);
  } else if (gamma) {
    v = _mm256_mul_ps(v, full ? _mm256_loadu_ps(gamma + j) : _mm256_maskload_ps(gamma + j, m));
  } else if (beta) {
    v = _mm256_add_ps(v, full ? _mm256_loadu_ps(beta + j) : _mm256_maskload_ps(beta + j, m));
  }
  return v;
}

// LayerNorm of one row; with `range` it also returns min/max (with 0) of the written values, so
// the fused quantization needs no separate min/max pass. One code path for layer_norm and the
// fused kernel: both write the same floats (ops.h: layer_norm_quantize == quantize(layer_norm)).
void layer_norm_row(const float* x, float* y, int64_t n, const float* gamma, const float* beta,
                    float eps, float* range) {
  const __m256i mt = tail_mask(n & 7);
  const int64_t n8 = n & ~int64_t(7);
  // Pass 1 (the only one that comes from memory): the sum. 8 accumulators (64 lanes) so that
  // the add latency does not bound the L1-resident passes.
  __m256 a0 = _mm256_setzero_ps(), a1 = a0, a2 = a0, a3 = a0, a4 = a0, a5 = a0, a6 = a0, a7 = a0;
  int64_t j = 0;
  for (; j + 64 <= n; j += 64) {
    a0 = _mm256_add_ps(a0, _mm256_loadu_ps(x + j));
    a1 = _mm256_add_ps(a1, _mm256_loadu_ps(x + j + 8));
    a2 = _mm256_add_ps(a2, _mm256_loadu_ps(x + j + 16));
    a3 = _mm256_add_ps(a3, _mm256_loadu_ps(x + j + 24));
    a4 = _mm256_add_ps(a4, _mm256_loadu_ps(x + j + 32));
    a5 = _mm256_add_ps(a5, _mm256_loadu_ps(x + j + 40));
    a6 = _mm256_add_ps(a6, _mm256_loadu_ps(x + j + 48));
    a7 = _mm256_add_ps(a7, _mm256_loadu_ps(x + j + 56));
  }
  for (; j < n8; j += 8) a0 = _mm256_add_ps(a0, _mm256_loadu_ps(x + j));
  if (j < n) a1 = _mm256_add_ps(a1, _mm256_maskload_ps(x + j, mt));  // masked lanes read 0
  const float mean = float(hsum_d(sum8(a0, a1, a2, a3, a4, a5, a6, a7)) / double(n));
  const __m256 vmean = _mm256_set1_ps(mean);
  // Pass 2: squared deviations, from L1.
  a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = _mm256_setzero_ps();
  for (j = 0; j + 64 <= n; j += 64) {
    a0 = sq_dev(x + j, vmean, a0);
    a1 = sq_dev(x + j + 8, vmean, a1);
    a2 = sq_dev(x + j + 16, vmean, a2);
    a3 = sq_dev(x + j + 24, vmean, a3);
    a4 = sq_dev(x + j + 32, vmean, a4);
    a5 = sq_dev(x + j + 40, vmean, a5);
    a6 = sq_dev(x + j + 48, vmean, a6);
    a7 = sq_dev(x + j + 56, vmean, a7);
  }
  for (; j < n8; j += 8) a0 = sq_dev(x + j, vmean, a0);
  if (j < n) {
    const __m256 d = _mm256_and_ps(_mm256_sub_ps(_mm256_maskload_ps(x + j, mt), vmean),
                                   _mm256_castsi256_ps(mt));
    a1 = _mm256_fmadd_ps(d, d, a1);
  }
  const double var = hsum_d(sum8(a0, a1, a2, a3, a4, a5, a6, a7)) / double(n);
  const __m256 vrstd = _mm256_set1_ps(float(1.0 / sqrt(var + double(eps))));
  // Pass 3: normalise, affine, store; min/max start at 0 (the rule's lo <= 0 <= hi). It also
  // prefetches, one line per 16 values, what lies 2 rows on (contiguous rows, as the fused
  // kernel's callers have them), so that memory keeps streaming while this row is computed in
  // L1: without it the fused kernel reached ~45 % of a read-only pass on Zen 3 (8192 x 1024,
  // bench_rows), with it ~60-70 %. A prefetch past the end of the buffer is harmless (no fault).
  __m256 vlo = _mm256_setzero_ps(), vhi = _mm256_setzero_ps();
  const __m256i all = _mm256_set1_epi32(-1);
  for (j = 0; j < n8; j += 8) {
    if ((j & 15) == 0) prefetch(x + j, 2 * n);
    const __m256 v = ln_value(_mm256_loadu_ps(x + j), vmean, vrstd, gamma, beta, j, all, true);
    _mm256_storeu_ps(y + j, v);
    if (range) {
      vlo = _mm256_min_ps(v, vlo);
      vhi = _mm256_max_ps(v, vhi);
    }
  }
  if (j < n) {
    __m256 v = ln_value(_mm256_maskload_ps(x + j, mt), vmean, vrstd, gamma, beta, j, mt, false);
    _mm256_maskstore_ps(y + j, mt, v);
    v = _mm256_and_ps(v, _mm256_castsi256_ps(mt));  // lanes past n: 0, harmless for min/max
    vlo = _mm256_min_ps(v, vlo);
    vhi = _mm256_max_ps(v, vhi);
  }
  if (range) {
    range[0] = hmin(vlo);
    range[1] = hmax(vhi);
  }
}

// Quantizes x with the row's min/max already known (rule in ops.h; quant_avx2.h).
void quantize_row(const float* x, int64_t n, int64_t k_padded, float lo, float hi, uint8_t* q,
                  float* scale, int32_t* zero) {
  float s, inv;
  int32_t z;
  quant_params(lo, hi, &s, &inv, &z);
  v256::quant_bytes(x, n, k_padded, inv, z, q);
  *scale = s;
  *zero = z;
}

}  // namespace

void layer_norm_avx2(const float* x, float* y, int64_t n, const float* gamma, const float* beta,
                     float eps) {
  layer_norm_row(x, y, n, gamma, beta, eps, nullptr);
}

void quantize_avx2(const float* x, int64_t n, int64_t k_padded, uint8_t* q, float* scale,
                   int32_t* zero) {
  float lo, hi;
  v256::quant_range(x, n, &lo, &hi);
  quantize_row(x, n, k_padded, lo, hi, q, scale, zero);
}

void layer_norm_quantize_avx2(const float* x, int64_t n, int64_t k_padded, const float* gamma,
                              const float* beta, float eps, float* tmp, uint8_t* q, float* scale,
                              int32_t* zero) {
  float range[2];
  layer_norm_row(x, tmp, n, gamma, beta, eps, range);
  quantize_row(tmp, n, k_padded, range[0], range[1], q, scale, zero);
}

void relu_avx2(float* x, int64_t n) {
  // max_ps(x, 0) = x > 0 ? x : 0, as the generic kernel (NaN and -0 give +0).
  const __m256 z = _mm256_setzero_ps();
  int64_t j = 0;
  for (; j + 8 <= n; j += 8) _mm256_storeu_ps(x + j, _mm256_max_ps(_mm256_loadu_ps(x + j), z));
  if (j < n) {
    const __m256i m = tail_mask(n - j);
    _mm256_maskstore_ps(x + j, m, _mm256_max_ps(_mm256_maskload_ps(x + j, m), z));
  }
}

void add_scaled_avx2(float* y, const float* x, int64_t n, const float* gamma) {
  if (!gamma) {
    add_avx2(y, x, y, n);  // y = y + x
    return;
  }
  int64_t j = 0;
  for (; j + 8 <= n; j += 8) {
    _mm256_storeu_ps(y + j, _mm256_fmadd_ps(_mm256_loadu_ps(x + j), _mm256_loadu_ps(gamma + j),
                                            _mm256_loadu_ps(y + j)));
  }
  if (j < n) {
    const __m256i m = tail_mask(n - j);
    _mm256_maskstore_ps(y + j, m, _mm256_fmadd_ps(_mm256_maskload_ps(x + j, m),
                                                  _mm256_maskload_ps(gamma + j, m),
                                                  _mm256_maskload_ps(y + j, m)));
  }
}

void add_avx2(const float* a, const float* b, float* y, int64_t n) {
  int64_t j = 0;
  for (; j + 8 <= n; j += 8)
    _mm256_storeu_ps(y + j, _mm256_add_ps(_mm256_loadu_ps(a + j), _mm256_loadu_ps(b + j)));
  if (j < n) {
    const __m256i m = tail_mask(n - j);
    _mm256_maskstore_ps(y + j, m, _mm256_add_ps(_mm256_maskload_ps(a + j, m),
                                                _mm256_maskload_ps(b + j, m)));
  }
}

}  // namespace kern
}  // namespace ffvo
