// Internal: AVX-512 vector operations for the flash-attention driver (attn_flash_driver.h),
// shared by the f32 (attn_flash_avx512.cpp) and bf16 (attn_flash_bf16.cpp) kernels. Include
// after vmath_avx512.h, only from files compiled with AVX-512 flags.
#pragma once
#include "vmath_avx512.h"

namespace ffvo {
namespace kern {
namespace {

struct Avx512Ops {
  using V = __m512;
  static constexpr int W = 16, kMaxQV = 4, kRK = 6, kRC = 6, kBlockKeys = 128;
  static V zero() { return _mm512_setzero_ps(); }
  static V set1(float x) { return _mm512_set1_ps(x); }
  static V load(const float* p) { return _mm512_loadu_ps(p); }
  static void store(float* p, V v) { _mm512_storeu_ps(p, v); }
  static V add(V a, V b) { return _mm512_add_ps(a, b); }
  static V sub(V a, V b) { return _mm512_sub_ps(a, b); }
  static V mul(V a, V b) { return _mm512_mul_ps(a, b); }
  static V div(V a, V b) { return _mm512_div_ps(a, b); }
  static V max(V a, V b) { return _mm512_max_ps(a, b); }
  static V min(V a, V b) { return _mm512_min_ps(a, b); }
  static V fmadd(V a, V b, V c) { return _mm512_fmadd_ps(a, b, c); }
  static V exp(V x) { return v512::exp_ps(x); }
};

// The f32 kernel's policy (also the int8 kernel's softmax and value pass): key blocks of 64,
// the lazy base-2 softmax and four query tiles per pass over K and V (attn_flash_driver.h), as
// the AVX2 kernel has since session 6. Blocks of 128 keys (the bf16 kernel's) put a 32 KiB V
// block and 32 KiB of P in the value pass: more than a 48 KiB L1; 64 keys keep both in it.
struct Avx512F32Ops : Avx512Ops {
  static constexpr int kBlockKeys = 64;
  static constexpr bool kLazySoftmax = true;
  static constexpr int kMultiTiles = 4;  // 256 queries per pass over K and V
  static V exp2(V x) { return v512::exp2_ps(x); }
  static V exp2z(V x) { return v512::exp2z_ps(x); }
  static bool any_gt(V a, V b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ) != 0; }
};

}  // namespace
}  // namespace kern
}  // namespace ffvo
