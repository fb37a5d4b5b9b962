// f32 flash attention on AVX2 + FMA (16 ymm registers): tiles of 24 queries (3 ymm), score
// microkernel 4 keys x 24 queries (12 accumulators), value microkernel 4 dims x 24 queries, key
// blocks of 64 and the lazy base-2 softmax of attn_flash_driver.h. Measured on an AMD EPYC
// Zen 3 (docs/perf_attention.md, session 6): 16 queries x 128 keys ran at ~55 % of the FMA peak,
// because the value pass re-read a 32 KiB V block plus 8 KiB of P once per 5 dims, which does
// not fit the 32 KiB L1; 64 keys keep V (16 KiB), P (6 KiB), Q and O in L1, and 3 query
// vectors per broadcast cut the loads per FMA from 0.7 to 0.58.
#include "attn_flash_driver.h"
#include "attn_kernels.h"
#include "vmath_avx2.h"

namespace ffvo {
namespace kern {
namespace {

struct Avx2Ops {
  using V = __m256;
  static constexpr int W = 8, kMaxQV = 3, kRK = 4, kRC = 4, kBlockKeys = 64;
  static constexpr bool kLazySoftmax = true;
  static constexpr int kMultiTiles = 4;  // 96 queries per pass over K and V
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
  static V exp2(V x) { return v256::exp2_ps(x); }
  static V exp2z(V x) { return v256::exp2z_ps(x); }
  static bool any_gt(V a, V b) { return _mm256_movemask_ps(_mm256_cmp_ps(a, b, _CMP_GT_OQ)) != 0; }
};

}  // namespace

void attn_flash_avx2(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool) {
  flash_run<F32Kernels<Avx2Ops>>(a, emulate_bf16, pool);
}

}  // namespace kern
}  // namespace ffvo
