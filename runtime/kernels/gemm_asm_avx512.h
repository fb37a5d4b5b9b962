// The 6×64 AVX-512 micro-tiles as inline assembly with fixed registers, shared by the *_avx512,
// *_vnni and *_bf16 kernel files. Why assembly: GCC 12 spills an array of 24 zmm accumulators
// to the stack once per instruction in some of these loops (measured: the VNNI tile fell from
// ~80 % to ~30 % of peak when its accumulator initialisation changed), so the register
// allocation is fixed here by hand and cannot regress with the compiler's mood.
//
// Registers: zmm8..zmm31 = accumulators, row r, vector j in zmm(8 + 4r + j); zmm1..zmm4 = the 4
// weight vectors of one k step; zmm5..zmm7 = broadcast activations (rotated); zmm0 = a constant.
// Accumulators are zeroed (first) or loaded from `out` ([6][64] of 4-byte values, row stride
// 256 bytes) and stored back there at the end. Rows past mr point at the last valid row; their
// sums land in out rows mr..5, which the caller ignores (out must have 6 rows of room).
#pragma once
#include <cstdint>

namespace ffvo {
namespace gemm_detail {
namespace {

#define FFVO_S(x) #x
#define FFVO_Z(n) "vpxord %%zmm" FFVO_S(n) ", %%zmm" FFVO_S(n) ", %%zmm" FFVO_S(n) "\n\t"
#define FFVO_L(n, off) "vmovdqu32 " FFVO_S(off) "(%[out]), %%zmm" FFVO_S(n) "\n\t"
#define FFVO_ST(n, off) "vmovdqu32 %%zmm" FFVO_S(n) ", " FFVO_S(off) "(%[out])\n\t"

#define FFVO_ZERO24                                                                    \
  FFVO_Z(8) FFVO_Z(9) FFVO_Z(10) FFVO_Z(11) FFVO_Z(12) FFVO_Z(13) FFVO_Z(14) FFVO_Z(15) \
  FFVO_Z(16) FFVO_Z(17) FFVO_Z(18) FFVO_Z(19) FFVO_Z(20) FFVO_Z(21) FFVO_Z(22) FFVO_Z(23) \
  FFVO_Z(24) FFVO_Z(25) FFVO_Z(26) FFVO_Z(27) FFVO_Z(28) FFVO_Z(29) FFVO_Z(30) FFVO_Z(31)
#define FFVO_ACC24(X)                                                                    \
  X(8, 0) X(9, 64) X(10, 128) X(11, 192) X(12, 256) X(13, 320) X(14, 384) X(15, 448)     \
  X(16, 512) X(17, 576) X(18, 640) X(19, 704) X(20, 768) X(21, 832) X(22, 896) X(23, 960) \
  X(24, 1024) X(25, 1088) X(26, 1152) X(27, 1216) X(28, 1280) X(29, 1344) X(30, 1408)    \
  X(31, 1472)

// One row: broadcast 4 bytes of row `ar` at idx+disp into zmm`b`, then 4 multiply-adds.
#define FFVO_ROW(BCAST, MAC, ar, disp, b, c0, c1, c2, c3)                               \
  BCAST " " FFVO_S(disp) "(%[" FFVO_S(ar) "],%[idx]), %%zmm" FFVO_S(b) "\n\t"           \
  MAC " %%zmm1, %%zmm" FFVO_S(b) ", %%zmm" FFVO_S(c0) "\n\t"                            \
  MAC " %%zmm2, %%zmm" FFVO_S(b) ", %%zmm" FFVO_S(c1) "\n\t"                            \
  MAC " %%zmm3, %%zmm" FFVO_S(b) ", %%zmm" FFVO_S(c2) "\n\t"                            \
  MAC " %%zmm4, %%zmm" FFVO_S(b) ", %%zmm" FFVO_S(c3) "\n\t"
#define FFVO_ROWS6(BCAST, MAC, disp)                                                    \
  FFVO_ROW(BCAST, MAC, a0, disp, 5, 8, 9, 10, 11)                                       \
  FFVO_ROW(BCAST, MAC, a1, disp, 6, 12, 13, 14, 15)                                     \
  FFVO_ROW(BCAST, MAC, a2, disp, 7, 16, 17, 18, 19)                                     \
  FFVO_ROW(BCAST, MAC, a3, disp, 5, 20, 21, 22, 23)                                     \
  FFVO_ROW(BCAST, MAC, a4, disp, 6, 24, 25, 26, 27)                                     \
  FFVO_ROW(BCAST, MAC, a5, disp, 7, 28, 29, 30, 31)
// The 4 weight vectors of one step: OP offset(%[w]) -> zmm1..4.
#define FFVO_LOADB(OP, o0, o1, o2, o3)                                                  \
  OP " " FFVO_S(o0) "(%[w]), %%zmm1\n\t" OP " " FFVO_S(o1) "(%[w]), %%zmm2\n\t"          \
  OP " " FFVO_S(o2) "(%[w]), %%zmm3\n\t" OP " " FFVO_S(o3) "(%[w]), %%zmm4\n\t"

#define FFVO_TILE_ASM(SETUP, BODY, STEP_W, STEP_A)                                      \
  __asm__ volatile(SETUP                                                                \
                   "test %[first], %[first]\n\t"                                         \
                   "jz 4f\n\t" FFVO_ZERO24 "jmp 5f\n\t"                                  \
                   "4:\n\t" FFVO_ACC24(FFVO_L) "5:\n\t"                                  \
                   "test %[n], %[n]\n\t"                                                 \
                   "jz 3f\n\t"                                                           \
                   "2:\n\t" BODY "add $" FFVO_S(STEP_W) ", %[w]\n\t"                     \
                   "add $" FFVO_S(STEP_A) ", %[idx]\n\t"                                 \
                   "dec %[n]\n\t"                                                        \
                   "jnz 2b\n\t"                                                          \
                   "3:\n\t" FFVO_ACC24(FFVO_ST)                                          \
                   : [w] "+r"(w), [idx] "+r"(idx), [n] "+r"(n)                           \
                   : [a0] "r"(a[0]), [a1] "r"(a[1]), [a2] "r"(a[2]), [a3] "r"(a[3]),      \
                     [a4] "r"(a[4]), [a5] "r"(a[5]), [out] "r"(out), [first] "r"(first), \
                     [mask] "m"(kBf16HiMask)                                             \
                   : "memory", "cc", "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5",     \
                     "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", "xmm11", "xmm12", "xmm13", \
                     "xmm14", "xmm15", "xmm16", "xmm17", "xmm18", "xmm19", "xmm20",      \
                     "xmm21", "xmm22", "xmm23", "xmm24", "xmm25", "xmm26", "xmm27",      \
                     "xmm28", "xmm29", "xmm30", "xmm31")

static const uint32_t kBf16HiMask = 0xffff0000u;

// Row pointers for a tile of mr rows (lda in bytes): rows past mr repeat the last row.
static inline void tile_rows(const void* a, int64_t lda_bytes, int mr, const uint8_t* (&rows)[6]) {
  const uint8_t* p = static_cast<const uint8_t*>(a);
  for (int r = 0; r < 6; ++r) rows[r] = p + (r < mr ? r : mr - 1) * lda_bytes;
}

// f32 weights [k][64], f32 activations: steps = k.
static inline void tile_asm_f32(const uint8_t* const (&a)[6], const uint8_t* w, int64_t n,
                                void* out, int64_t first) {
  int64_t idx = 0;
  FFVO_TILE_ASM("", FFVO_LOADB("vmovups", 0, 64, 128, 192) FFVO_ROWS6("vbroadcastss", "vfmadd231ps", 0),
                256, 4);
}

// f16 weights [k][64] (F16C widening), f32 activations: steps = k.
static inline void tile_asm_f16(const uint8_t* const (&a)[6], const uint8_t* w, int64_t n,
                                void* out, int64_t first) {
  int64_t idx = 0;
  FFVO_TILE_ASM("", FFVO_LOADB("vcvtph2ps", 0, 32, 64, 96) FFVO_ROWS6("vbroadcastss", "vfmadd231ps", 0),
                128, 4);
}

// bf16 weight pairs [k/2][64][2] widened to f32 (even k: shift left 16; odd k: mask the high
// half), f32 activations: steps = k pairs (2 k each; K must be even here).
static inline void tile_asm_bf16w(const uint8_t* const (&a)[6], const uint8_t* w, int64_t n,
                                  void* out, int64_t first) {
  int64_t idx = 0;
  FFVO_TILE_ASM("vpbroadcastd %[mask], %%zmm0\n\t",
                "vpslld $16, 0(%[w]), %%zmm1\n\tvpslld $16, 64(%[w]), %%zmm2\n\t"
                "vpslld $16, 128(%[w]), %%zmm3\n\tvpslld $16, 192(%[w]), %%zmm4\n\t"
                FFVO_ROWS6("vbroadcastss", "vfmadd231ps", 0)
                "vpandd 0(%[w]), %%zmm0, %%zmm1\n\tvpandd 64(%[w]), %%zmm0, %%zmm2\n\t"
                "vpandd 128(%[w]), %%zmm0, %%zmm3\n\tvpandd 192(%[w]), %%zmm0, %%zmm4\n\t"
                FFVO_ROWS6("vbroadcastss", "vfmadd231ps", 4),
                256, 8);
}

// u8 activations × s8 weights [k/4][64][4], int32 accumulators (vpdpbusd): steps = 4-k groups.
static inline void tile_asm_u8s8(const uint8_t* const (&a)[6], const uint8_t* w, int64_t n,
                                 void* out, int64_t first) {
  int64_t idx = 0;
  FFVO_TILE_ASM("", FFVO_LOADB("vmovdqu32", 0, 64, 128, 192) FFVO_ROWS6("vpbroadcastd", "vpdpbusd", 0),
                256, 4);
}

// bf16 activations × bf16 weight pairs [k/2][64][2], f32 accumulators (vdpbf16ps): steps = pairs.
static inline void tile_asm_bf16dot(const uint8_t* const (&a)[6], const uint8_t* w, int64_t n,
                                    void* out, int64_t first) {
  int64_t idx = 0;
  FFVO_TILE_ASM("", FFVO_LOADB("vmovdqu32", 0, 64, 128, 192) FFVO_ROWS6("vpbroadcastd", "vdpbf16ps", 0),
                256, 4);
}

}  // namespace
}  // namespace gemm_detail
}  // namespace ffvo
