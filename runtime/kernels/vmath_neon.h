// NEON vector math for the aarch64 kernels (*_neon*.cpp; Advanced SIMD is baseline on aarch64).
// exp: the same Cody-Waite reduction and degree-7 polynomial as vmath_avx512.h / vmath_avx2.h,
// 2^n built in the exponent bits (the argument is clamped so that n stays a normal exponent).
#pragma once
#include <arm_neon.h>

namespace ffvo {
namespace vneon {

static inline float32x4_t exp_ps(float32x4_t x) {
  const float32x4_t lo = vdupq_n_f32(-87.33654f), hi = vdupq_n_f32(88.3762626647949f);
  const uint32x4_t keep = vcgeq_f32(x, lo);  // false for x < lo and for NaN
  x = vmaxq_f32(vminq_f32(x, hi), lo);
  const float32x4_t n = vrndnq_f32(vmulq_f32(x, vdupq_n_f32(1.44269504088896341f)));
  float32x4_t r = vfmsq_f32(x, n, vdupq_n_f32(0.693145751953125f));
  r = vfmsq_f32(r, n, vdupq_n_f32(1.428606765330187045e-06f));
  float32x4_t p = vdupq_n_f32(1.0f / 5040);
  p = vfmaq_f32(vdupq_n_f32(1.0f / 720), p, r);
  p = vfmaq_f32(vdupq_n_f32(1.0f / 120), p, r);
  p = vfmaq_f32(vdupq_n_f32(1.0f / 24), p, r);
  p = vfmaq_f32(vdupq_n_f32(1.0f / 6), p, r);
  p = vfmaq_f32(vdupq_n_f32(0.5f), p, r);
  p = vfmaq_f32(vdupq_n_f32(1.0f), p, r);
  p = vfmaq_f32(vdupq_n_f32(1.0f), p, r);
  // n in [-126, 127]: 2^n = (n + 127) << 23.
  const int32x4_t e = vshlq_n_s32(vaddq_s32(vcvtq_s32_f32(n), vdupq_n_s32(127)), 23);
  const float32x4_t y = vmulq_f32(p, vreinterpretq_f32_s32(e));
  return vreinterpretq_f32_u32(vandq_u32(vreinterpretq_u32_f32(y), keep));
}

// GELU(x) = 0.5 x (1 + erf(x/sqrt2)): the same two-branch scheme and coefficients as
// vmath_avx512.h's gelu_ps (odd Taylor series of erf for |x/sqrt2| < 0.5, otherwise the
// Numerical Recipes erfc fit with exp(-x^2/2) split exactly through the FMA residual).
static inline float32x4_t gelu_ps(float32x4_t x) {
  const float32x4_t one = vdupq_n_f32(1.0f), half = vdupq_n_f32(0.5f);
  const float32x4_t u = vmulq_f32(x, vdupq_n_f32(0.70710678118654752f));
  const float32x4_t u2 = vmulq_f32(u, u);
  float32x4_t s = vdupq_n_f32(-1.0f / 75600);
  s = vfmaq_f32(vdupq_n_f32(1.0f / 9360), s, u2);
  s = vfmaq_f32(vdupq_n_f32(-1.0f / 1320), s, u2);
  s = vfmaq_f32(vdupq_n_f32(1.0f / 216), s, u2);
  s = vfmaq_f32(vdupq_n_f32(-1.0f / 42), s, u2);
  s = vfmaq_f32(vdupq_n_f32(1.0f / 10), s, u2);
  s = vfmaq_f32(vdupq_n_f32(-1.0f / 3), s, u2);
  s = vfmaq_f32(one, s, u2);
  const float32x4_t erf_small = vmulq_f32(vmulq_f32(u, s), vdupq_n_f32(1.12837916709551257f));
  const float32x4_t half_x = vmulq_f32(x, half);
  const float32x4_t g_small = vfmaq_f32(half_x, half_x, erf_small);

  const float32x4_t z = vabsq_f32(u);
  const float32x4_t t = vdivq_f32(one, vfmaq_f32(one, z, half));
  float32x4_t p = vdupq_n_f32(0.17087277f);
  p = vfmaq_f32(vdupq_n_f32(-0.82215223f), p, t);
  p = vfmaq_f32(vdupq_n_f32(1.48851587f), p, t);
  p = vfmaq_f32(vdupq_n_f32(-1.13520398f), p, t);
  p = vfmaq_f32(vdupq_n_f32(0.27886807f), p, t);
  p = vfmaq_f32(vdupq_n_f32(-0.18628806f), p, t);
  p = vfmaq_f32(vdupq_n_f32(0.09678418f), p, t);
  p = vfmaq_f32(vdupq_n_f32(0.37409196f), p, t);
  p = vfmaq_f32(vdupq_n_f32(1.00002368f), p, t);
  p = vfmaq_f32(vdupq_n_f32(-1.26551223f), p, t);
  const float32x4_t hi = vmulq_f32(x, x);
  const float32x4_t lo = vfmaq_f32(vnegq_f32(hi), x, x);  // x*x - hi, exact
  const float32x4_t e_hi = exp_ps(vmulq_f32(hi, vdupq_n_f32(-0.5f)));
  const float32x4_t e_lo = exp_ps(vfmsq_f32(p, lo, half));
  const float32x4_t half_erfc = vmulq_f32(vmulq_f32(t, vmulq_f32(e_hi, e_lo)), half);
  const uint32x4_t neg = vcltq_f32(x, vdupq_n_f32(0.0f));
  const float32x4_t factor = vbslq_f32(neg, half_erfc, vsubq_f32(one, half_erfc));
  const float32x4_t g_large = vmulq_f32(x, factor);
  return vbslq_f32(vcltq_f32(z, half), g_small, g_large);
}

}  // namespace vneon
}  // namespace ffvo
