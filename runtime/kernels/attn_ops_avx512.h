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

}  // namespace
}  // namespace kern
}  // namespace ffvo
