// Portable LayerNorm and per-token quantization rows (also the scalar reference of the tests).
// Statistics accumulate in double: this is the reference every optimised level is held to.
#include <algorithm>
#include <cmath>

#include "vmath_kernels.h"

namespace ffvo {
namespace kern {

void quant_params(float lo, float hi, float* scale, float* inv, int32_t* zero) {
  lo = std::min(lo, 0.0f);
  hi = std::max(hi, 0.0f);
  const float s = hi > lo ? (hi - lo) / 255.0f : 1.0f;
  const float r = 1.0f / s;
  const float z = std::nearbyint(-lo * r);
  *scale = s;
  *inv = r;
  *zero = int32_t(std::min(255.0f, std::max(0.0f, z)));
}

namespace {

void layer_norm_generic(const float* x, float* y, int64_t n, const float* gamma,
                        const float* beta, float eps) {
  double sum = 0;
  for (int64_t j = 0; j < n; ++j) sum += x[j];
  const double mean = sum / double(n);
  double sq = 0;
  for (int64_t j = 0; j < n; ++j) {
    double d = x[j] - mean;
    sq += d * d;
  }
  const float meanf = float(mean);
  const float rstd = float(1.0 / std::sqrt(sq / double(n) + double(eps)));
  for (int64_t j = 0; j < n; ++j) {
    float v = (x[j] - meanf) * rstd;
    if (gamma) v *= gamma[j];
    if (beta) v += beta[j];
    y[j] = v;
  }
}

void quantize_generic(const float* x, int64_t n, int64_t k_padded, uint8_t* q, float* scale,
                      int32_t* zero) {
  float lo = 0.0f, hi = 0.0f;
  for (int64_t j = 0; j < n; ++j) {
    lo = std::min(lo, x[j]);
    hi = std::max(hi, x[j]);
  }
  float s, inv;
  int32_t z;
  quant_params(lo, hi, &s, &inv, &z);
  const float zf = float(z);
  for (int64_t j = 0; j < n; ++j) {
    float v = std::nearbyint(x[j] * inv) + zf;
    q[j] = uint8_t(std::min(255.0f, std::max(0.0f, v)));
  }
  for (int64_t j = n; j < k_padded; ++j) q[j] = uint8_t(z);
  *scale = s;
  *zero = z;
}

void layer_norm_quantize_generic(const float* x, int64_t n, int64_t k_padded, const float* gamma,
                                 const float* beta, float eps, float* tmp, uint8_t* q,
                                 float* scale, int32_t* zero) {
  layer_norm_generic(x, tmp, n, gamma, beta, eps);
  quantize_generic(tmp, n, k_padded, q, scale, zero);
}

void gelu_generic(float* x, int64_t n) {
  for (int64_t j = 0; j < n; ++j) {
    double v = x[j];
    x[j] = float(0.5 * v * std::erfc(-v * 0.70710678118654752440));
  }
}

void relu_generic(float* x, int64_t n) {
  for (int64_t j = 0; j < n; ++j) x[j] = x[j] > 0.0f ? x[j] : 0.0f;
}

void softmax_generic(float* x, int64_t n) {
  float m = -INFINITY;
  for (int64_t j = 0; j < n; ++j) m = std::max(m, x[j]);
  double sum = 0;
  for (int64_t j = 0; j < n; ++j) {
    float e = std::exp(x[j] - m);
    x[j] = e;
    sum += e;
  }
  const float inv = float(1.0 / sum);
  for (int64_t j = 0; j < n; ++j) x[j] *= inv;
}

void add_scaled_generic(float* y, const float* x, int64_t n, const float* gamma) {
  if (gamma) {
    for (int64_t j = 0; j < n; ++j) y[j] += x[j] * gamma[j];
  } else {
    for (int64_t j = 0; j < n; ++j) y[j] += x[j];
  }
}

void add_generic(const float* a, const float* b, float* y, int64_t n) {
  for (int64_t j = 0; j < n; ++j) y[j] = a[j] + b[j];
}

}  // namespace

const RowKernels kRowKernelsGeneric = {
    "generic",       layer_norm_generic, quantize_generic, layer_norm_quantize_generic,
    gelu_generic,    relu_generic,       softmax_generic,  add_scaled_generic,
    add_generic,
};

}  // namespace kern
}  // namespace ffvo
