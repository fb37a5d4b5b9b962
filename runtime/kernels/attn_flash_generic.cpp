// Portable flash attention: the same tiled algorithm and microkernel shape as the SIMD levels
// over a 4-float "vector" the compiler maps to SSE2 registers, with the lazy base-2 softmax;
// exp2 is std::exp2 per lane.
#include <cmath>

#include "attn_flash_driver.h"
#include "attn_kernels.h"

namespace ffvo {
namespace kern {
namespace {

struct Vec4 {
  float x[4];
};

struct GenericOps {
  using V = Vec4;
  static constexpr int W = 4, kMaxQV = 2, kRK = 4, kRC = 4, kBlockKeys = 128;
  static V zero() { return V{{0, 0, 0, 0}}; }
  static V set1(float a) { return V{{a, a, a, a}}; }
  static V load(const float* p) { return V{{p[0], p[1], p[2], p[3]}}; }
  static void store(float* p, V v) {
    for (int i = 0; i < 4; ++i) p[i] = v.x[i];
  }
#define FFVO_LANES(expr) \
  V r;                   \
  for (int i = 0; i < 4; ++i) r.x[i] = (expr); \
  return r
  static V add(V a, V b) { FFVO_LANES(a.x[i] + b.x[i]); }
  static V sub(V a, V b) { FFVO_LANES(a.x[i] - b.x[i]); }
  static V mul(V a, V b) { FFVO_LANES(a.x[i] * b.x[i]); }
  static V div(V a, V b) { FFVO_LANES(a.x[i] / b.x[i]); }
  static V max(V a, V b) { FFVO_LANES(a.x[i] > b.x[i] ? a.x[i] : b.x[i]); }
  static V min(V a, V b) { FFVO_LANES(a.x[i] < b.x[i] ? a.x[i] : b.x[i]); }
  static V fmadd(V a, V b, V c) { FFVO_LANES(a.x[i] * b.x[i] + c.x[i]); }
  static V exp(V a) { FFVO_LANES(std::exp(a.x[i])); }
  // The lazy softmax of attn_flash_driver.h (the same algorithm as the AVX2 level).
  static constexpr bool kLazySoftmax = true;
  static constexpr int kMultiTiles = 4;
  static V exp2(V a) { FFVO_LANES(std::exp2(a.x[i])); }
  static V exp2z(V a) { FFVO_LANES(std::exp2(a.x[i])); }
#undef FFVO_LANES
  static bool any_gt(V a, V b) {
    for (int i = 0; i < 4; ++i)
      if (a.x[i] > b.x[i]) return true;
    return false;
  }
};

}  // namespace

void attn_flash_generic(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool) {
  flash_run<F32Kernels<GenericOps>>(a, emulate_bf16, pool);
}

}  // namespace kern
}  // namespace ffvo
