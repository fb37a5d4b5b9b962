// Internal: bf16 packing helpers shared by the bf16 attention kernels (vdpbf16ps and AMX).
// Include after vmath_avx512.h, only from files compiled with the *_bf16 flags.
#pragma once
#include "vmath_avx512.h"

namespace ffvo {
namespace kern {
namespace {

// 16 bf16 pairs (a[i], b[i]) from two f32 vectors, a in the low half of each 32-bit word.
inline __m512i pair_bf16(__m512 a, __m512 b) {
  const __m512i idx = _mm512_set_epi16(31, 15, 30, 14, 29, 13, 28, 12, 27, 11, 26, 10, 25, 9, 24, 8,
                                       23, 7, 22, 6, 21, 5, 20, 4, 19, 3, 18, 2, 17, 1, 16, 0);
  return _mm512_permutexvar_epi16(idx, (__m512i)_mm512_cvtne2ps_pbh(b, a));
}

// 32 consecutive values x[0..31] as 16 bf16 pairs (x[2p], x[2p+1]), x[2p] in the low half.
inline __m512i adjacent_pairs_bf16(__m512 lo16, __m512 hi16) {
  return (__m512i)_mm512_cvtne2ps_pbh(hi16, lo16);
}

// In-place transpose of a 16 x 16 matrix of 32-bit words held as 16 row vectors.
inline void transpose16x16_epi32(__m512i r[16]) {
  __m512i a[16], b[16];
  for (int i = 0; i < 8; ++i) {
    a[2 * i] = _mm512_unpacklo_epi32(r[2 * i], r[2 * i + 1]);
    a[2 * i + 1] = _mm512_unpackhi_epi32(r[2 * i], r[2 * i + 1]);
  }
  // b[4i + k], 128-bit lane L: column 4L + k of rows 4i .. 4i + 3.
  for (int i = 0; i < 4; ++i) {
    b[4 * i + 0] = _mm512_unpacklo_epi64(a[4 * i], a[4 * i + 2]);
    b[4 * i + 1] = _mm512_unpackhi_epi64(a[4 * i], a[4 * i + 2]);
    b[4 * i + 2] = _mm512_unpacklo_epi64(a[4 * i + 1], a[4 * i + 3]);
    b[4 * i + 3] = _mm512_unpackhi_epi64(a[4 * i + 1], a[4 * i + 3]);
  }
  for (int k = 0; k < 4; ++k) {
    const __m512i p0 = _mm512_shuffle_i32x4(b[k], b[4 + k], 0x44);
    const __m512i p1 = _mm512_shuffle_i32x4(b[k], b[4 + k], 0xEE);
    const __m512i q0 = _mm512_shuffle_i32x4(b[8 + k], b[12 + k], 0x44);
    const __m512i q1 = _mm512_shuffle_i32x4(b[8 + k], b[12 + k], 0xEE);
    r[k] = _mm512_shuffle_i32x4(p0, q0, 0x88);
    r[4 + k] = _mm512_shuffle_i32x4(p0, q0, 0xDD);
    r[8 + k] = _mm512_shuffle_i32x4(p1, q1, 0x88);
    r[12 + k] = _mm512_shuffle_i32x4(p1, q1, 0xDD);
  }
}

}  // namespace
}  // namespace kern
}  // namespace ffvo
