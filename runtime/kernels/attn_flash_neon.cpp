// f32 flash attention on NEON (32 q registers): tiles of up to 16 queries (4 × f32x4), score
// microkernel 4 keys × 16 queries and value microkernel 4 dims × 16 queries (16 accumulators
// each). The algorithm is attn_flash_driver.h's, shared with every level.
#include "attn_flash_driver.h"
#include "kernels_neon.h"
#include "vmath_neon.h"

namespace ffvo {
namespace kern {
namespace {

struct NeonOps {
  using V = float32x4_t;
  static constexpr int W = 4, kMaxQV = 4, kRK = 4, kRC = 4, kBlockKeys = 128;
  static V zero() { return vdupq_n_f32(0.0f); }
  static V set1(float x) { return vdupq_n_f32(x); }
  static V load(const float* p) { return vld1q_f32(p); }
  static void store(float* p, V v) { vst1q_f32(p, v); }
  static V add(V a, V b) { return vaddq_f32(a, b); }
  static V sub(V a, V b) { return vsubq_f32(a, b); }
  static V mul(V a, V b) { return vmulq_f32(a, b); }
  static V div(V a, V b) { return vdivq_f32(a, b); }
  static V max(V a, V b) { return vmaxq_f32(a, b); }
  static V min(V a, V b) { return vminq_f32(a, b); }
  static V fmadd(V a, V b, V c) { return vfmaq_f32(c, a, b); }
  static V exp(V x) { return vneon::exp_ps(x); }
};

}  // namespace

void attn_flash_neon(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool) {
  flash_run<F32Kernels<NeonOps>>(a, emulate_bf16, pool);
}

}  // namespace kern
}  // namespace ffvo
