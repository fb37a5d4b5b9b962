// f32 flash attention on AVX2 + FMA (16 ymm registers): tiles of 16 queries (2 ymm), score
// microkernel 5 keys x 16 queries (10 accumulators), value microkernel 5 dims x 16 queries.
#include "attn_flash_driver.h"
#include "attn_kernels.h"
#include "vmath_avx2.h"

namespace ffvo {
namespace kern {
namespace {

struct Avx2Ops {
  using V = __m256;
  static constexpr int W = 8, kMaxQV = 2, kRK = 5, kRC = 5, kBlockKeys = 128;
  static V zero() { return _mm256_setzero_ps(); }
  static V set1(float x) { return _mm256_set1_ps(x); }
  static V load(const float* p) { return _mm256_loadu_ps(p); }
  static void store(float* p, V v) { _mm256_storeu_ps(p, v); }
  static V add(V a, V b) { return _mm256_add_ps(a, b); }
  static V sub(V a, V b) { return _mm256_sub_ps(a, b); }
  static V mul(V a, V b) { return _mm256_mul_ps(a, b); }
  static V div(V a, V b) { return _mm256_div_ps(a, b); }
  static V max(V a, V b) { return _mm256_max_ps(a, b); }
  static V min(V a, V b) { return _mm256_min_ps(a, b); }
  static V fmadd(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
  static V exp(V x) { return v256::exp_ps(x); }
};

}  // namespace

void attn_flash_avx2(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool) {
  flash_run<F32Kernels<Avx2Ops>>(a, emulate_bf16, pool);
}

}  // namespace kern
}  // namespace ffvo
