// NEON row kernels: GELU (vector erf form of vmath_neon.h instead of the generic level's
// per-element double erfc, which dominates the MLP epilogue otherwise) and softmax (vector exp).
// LayerNorm, quantize and the adds keep the generic rows: they are memory-bound and the
// compiler's auto-vectorised loops are already NEON at -O2.
#include <cmath>

#include "kernels_neon.h"
#include "vmath_neon.h"

namespace ffvo {
namespace kern {
namespace {

// A row tail of n < 4 values through one vector (padded with `fill`).
inline float32x4_t load_tail(const float* x, int64_t n, float fill) {
  float b[4] = {fill, fill, fill, fill};
  for (int64_t i = 0; i < n; ++i) b[i] = x[i];
  return vld1q_f32(b);
}
inline void store_tail(float* x, int64_t n, float32x4_t v) {
  float b[4];
  vst1q_f32(b, v);
  for (int64_t i = 0; i < n; ++i) x[i] = b[i];
}

void gelu_neon(float* x, int64_t n) {
  int64_t j = 0;
  for (; j + 4 <= n; j += 4) vst1q_f32(x + j, vneon::gelu_ps(vld1q_f32(x + j)));
  if (j < n) store_tail(x + j, n - j, vneon::gelu_ps(load_tail(x + j, n - j, 0.0f)));
}

// The sum of the exponentials is kept in f64 lanes, as the generic row keeps it in a double: in
// four f32 lanes a 4099-wide row lost ~1e-6 relative, the test's bound.
inline float64x2_t add_f64(float64x2_t acc, float32x4_t e) {
  return vaddq_f64(vaddq_f64(acc, vcvt_f64_f32(vget_low_f32(e))), vcvt_high_f64_f32(e));
}

void softmax_neon(float* x, int64_t n) {
  float32x4_t vmax = vdupq_n_f32(-INFINITY);
  int64_t j = 0;
  for (; j + 4 <= n; j += 4) vmax = vmaxq_f32(vmax, vld1q_f32(x + j));
  float mx = vmaxvq_f32(vmax);
  for (; j < n; ++j) mx = x[j] > mx ? x[j] : mx;
  const float32x4_t vm = vdupq_n_f32(mx);
  float64x2_t vsum = vdupq_n_f64(0.0);
  for (j = 0; j + 4 <= n; j += 4) {
    const float32x4_t e = vneon::exp_ps(vsubq_f32(vld1q_f32(x + j), vm));
    vsum = add_f64(vsum, e);
    vst1q_f32(x + j, e);
  }
  if (j < n) {  // padding lanes are -inf: exp gives 0
    const float32x4_t e = vneon::exp_ps(vsubq_f32(load_tail(x + j, n - j, -INFINITY), vm));
    vsum = add_f64(vsum, e);
    store_tail(x + j, n - j, e);
  }
  const float32x4_t inv = vdupq_n_f32(float(1.0 / vaddvq_f64(vsum)));
  for (j = 0; j + 4 <= n; j += 4) vst1q_f32(x + j, vmulq_f32(vld1q_f32(x + j), inv));
  if (j < n) store_tail(x + j, n - j, vmulq_f32(load_tail(x + j, n - j, 0.0f), inv));
}

}  // namespace

const RowKernels& row_kernels_neon() {
  static const RowKernels table = [] {
    RowKernels t = kRowKernelsGeneric;
    t.name = "neon";
    t.gelu = gelu_neon;
    t.softmax = softmax_neon;
    return t;
  }();
  return table;
}

}  // namespace kern
}  // namespace ffvo
