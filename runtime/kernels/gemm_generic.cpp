// Portable C++ kernels for every weight type (the Generic ISA level, and the first ARM path).
// Written so the compiler can vectorise the 64-column inner loop with baseline SSE2.
#include <cmath>
#include <cstring>

#include "ffvo/runtime/half.h"
#include "gemm_kernels.h"

namespace ffvo {
namespace gemm_detail {

float gelu_exact(float x) { return 0.5f * x * (1.0f + std::erf(x * 0.70710678118654752f)); }

void epilogue_row_scalar(const GemmArgs& g, int64_t m, int64_t n0, int64_t cols, const float* bias,
                         float* y) {
  const Epilogue& ep = g.ep;
  for (int64_t j = 0; j < cols; ++j) {
    float v = y[j] + bias[j];
    if (ep.act == Activation::Gelu) v = gelu_exact(v);
    else if (ep.act == Activation::Relu) v = v > 0.0f ? v : 0.0f;
    if (ep.residual) {
      float r = ep.residual[m * ep.ld_residual + n0 + j];
      v = ep.gamma ? r + ep.gamma[n0 + j] * v : r + v;
    }
    y[j] = v;
  }
  if (g.c) std::memcpy(g.c + m * g.ldc + n0, y, size_t(cols) * sizeof(float));
  if (ep.bf16_out) {
    uint16_t* o = ep.bf16_out + m * ep.ld_bf16 + n0;
    for (int64_t j = 0; j < cols; ++j) o[j] = f32_to_bf16(y[j]);
  }
}

namespace {

constexpr int64_t P = kPanelN;

int64_t panel_cols(const GemmArgs& g, int64_t p) {
  int64_t c = g.n - p * P;
  return c < P ? c : P;
}

// Float weights of any storage type, widened to f32 per k row of the panel.
template <class Widen>
void panel_float(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1, Widen widen) {
  const uint8_t* panel = g.w + size_t(p) * g.panel_bytes;
  const float* bias = reinterpret_cast<const float*>(panel + kFloatBiasOff);
  const float* a = static_cast<const float*>(g.a);
  float wrow[P], acc[P];
  for (int64_t m = m0; m < m1; ++m) {
    for (int64_t j = 0; j < P; ++j) acc[j] = 0.0f;
    const float* ar = a + m * g.lda;
    for (int64_t k = 0; k < g.k; ++k) {
      widen(panel + kFloatWeightOff, k, wrow);
      const float av = ar[k];
      for (int64_t j = 0; j < P; ++j) acc[j] += av * wrow[j];
    }
    epilogue_row_scalar(g, m, p * P, panel_cols(g, p), bias, acc);
  }
}

void panel_f32(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  panel_float(g, p, m0, m1, [](const uint8_t* w, int64_t k, float* row) {
    std::memcpy(row, w + size_t(k) * P * 4, P * 4);
  });
}

void panel_f16(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  panel_float(g, p, m0, m1, [](const uint8_t* w, int64_t k, float* row) {
    const uint16_t* h = reinterpret_cast<const uint16_t*>(w) + k * P;
    for (int64_t j = 0; j < P; ++j) row[j] = f16_to_f32(h[j]);
  });
}

void panel_bf16(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  panel_float(g, p, m0, m1, [](const uint8_t* w, int64_t k, float* row) {
    // Pair layout: element (k, j) sits at [(k/2)][j][k%2].
    const uint16_t* h = reinterpret_cast<const uint16_t*>(w) + (k >> 1) * 2 * P + (k & 1);
    for (int64_t j = 0; j < P; ++j) row[j] = bf16_to_f32(h[2 * j]);
  });
}

void panel_s8(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* panel = g.w + size_t(p) * g.panel_bytes;
  const int32_t* colsum = reinterpret_cast<const int32_t*>(panel + kS8ColsumOff);
  const float* wscale = reinterpret_cast<const float*>(panel + kS8ScaleOff);
  const float* bias = reinterpret_cast<const float*>(panel + kS8BiasOff);
  const int8_t* w = reinterpret_cast<const int8_t*>(panel + kS8WeightOff);
  const uint8_t* a = static_cast<const uint8_t*>(g.a);
  const int64_t groups = k_pad4(g.k) / 4, cols = panel_cols(g, p);
  int32_t acc[P];
  float y[P];
  for (int64_t m = m0; m < m1; ++m) {
    for (int64_t j = 0; j < P; ++j) acc[j] = 0;
    const uint8_t* ar = a + m * g.lda;
    for (int64_t q = 0; q < groups; ++q) {
      const int8_t* wq = w + q * P * 4;
      const int32_t a0 = ar[4 * q], a1 = ar[4 * q + 1], a2 = ar[4 * q + 2], a3 = ar[4 * q + 3];
      for (int64_t j = 0; j < P; ++j)
        acc[j] += a0 * wq[4 * j] + a1 * wq[4 * j + 1] + a2 * wq[4 * j + 2] + a3 * wq[4 * j + 3];
    }
    const int32_t zero = g.a_zero[m];
    for (int64_t j = 0; j < P; ++j) acc[j] -= zero * colsum[j];
    if (g.s32) {
      std::memcpy(g.s32 + m * g.ld_s32 + p * P, acc, size_t(cols) * 4);
      continue;
    }
    const float sa = g.a_scale[m];
    for (int64_t j = 0; j < cols; ++j) y[j] = float(acc[j]) * (sa * wscale[j]);
    epilogue_row_scalar(g, m, p * P, cols, bias, y);
  }
}

}  // namespace

bool gemm_kernels_generic(WeightType t, GemmKernel* out) {
  switch (t) {
    case WeightType::F32: *out = {panel_f32, "gemm_f32_f32_1x64_generic", AKind::F32, 1}; return true;
    case WeightType::F16: *out = {panel_f16, "gemm_f32_f16_1x64_generic", AKind::F32, 1}; return true;
    case WeightType::BF16: *out = {panel_bf16, "gemm_f32_bf16w_1x64k2_generic", AKind::F32, 1}; return true;
    case WeightType::S8: *out = {panel_s8, "gemm_u8s8_s32_1x64c4_generic", AKind::U8, 1}; return true;
  }
  return false;
}

}  // namespace gemm_detail
}  // namespace ffvo
