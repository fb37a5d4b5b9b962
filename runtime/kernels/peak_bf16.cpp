// AVX512-BF16 and AMX peak loops (ffvo/runtime/peak.h). vdpbf16ps (bf16 pairs, f32 sums) on
// 24 independent zmm accumulators, the inputs in zmm0 / zmm1; TDPBF16PS and TDPBUSD on four
// independent accumulator tiles (the 2 x 2 block of the AMX kernels), the A and B tiles loaded
// once from a zero buffer, so the loops touch registers and tiles only. Inline assembly (the
// AMX instructions need no compiler flag); callers check the CPU (AMX: also
// amx_tiles_permitted()). Each returns the instructions retired. Nothing from the standard
// library or shared inline code here (isa_local.h; amx_tiles.h is internal-linkage).
#include <stdint.h>

#include "amx_tiles.h"

// X(r) once per accumulator register zmm8 ... zmm31.
#define FFVO_EACH24(X)                                                                             \
  X("8") X("9") X("10") X("11") X("12") X("13") X("14") X("15") X("16") X("17") X("18")            \
  X("19") X("20") X("21") X("22") X("23") X("24") X("25") X("26") X("27") X("28") X("29")          \
  X("30") X("31")
#define FFVO_ZERO(r) "vpxord %%zmm" r ", %%zmm" r ", %%zmm" r "\n\t"
// zmm0, zmm1: the inputs broadcast from 32-bit patterns (zmm2: a product temporary).
#define FFVO_PEAK_ZMM(BODY)                                                                        \
  __asm__ volatile(                                                                                \
      "vpbroadcastd %k[a], %%zmm0\n\t"                                                             \
      "vpbroadcastd %k[b], %%zmm1\n\t" FFVO_EACH24(FFVO_ZERO)                                      \
      "1:\n\t" FFVO_EACH24(BODY)                                                                   \
      "dec %[n]\n\t"                                                                               \
      "jnz 1b\n\t"                                                                                 \
      "vzeroupper\n\t"                                                                             \
      : [n] "+r"(n)                                                                                \
      : [a] "r"(a_bits), [b] "r"(b_bits)                                                           \
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9",            \
        "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "xmm15", "xmm16", "xmm17", "xmm18",           \
        "xmm19", "xmm20", "xmm21", "xmm22", "xmm23", "xmm24", "xmm25", "xmm26", "xmm27",           \
        "xmm28", "xmm29", "xmm30", "xmm31", "cc")
#define FFVO_BF16(r) "vdpbf16ps %%zmm1, %%zmm0, %%zmm" r "\n\t"
// Four accumulator tiles tmm0-3 += A (tmm4 / tmm5) x B (tmm6 / tmm7).
#define FFVO_PEAK_AMX(OP)                                                                          \
  __asm__ volatile(                                                                                \
      "tilezero %%tmm0\n\t"                                                                        \
      "tilezero %%tmm1\n\t"                                                                        \
      "tilezero %%tmm2\n\t"                                                                        \
      "tilezero %%tmm3\n\t"                                                                        \
      "tileloadd (%[z],%[s],1), %%tmm4\n\t"                                                        \
      "tileloadd (%[z],%[s],1), %%tmm5\n\t"                                                        \
      "tileloadd (%[z],%[s],1), %%tmm6\n\t"                                                        \
      "tileloadd (%[z],%[s],1), %%tmm7\n\t"                                                        \
      "1:\n\t" OP " %%tmm6, %%tmm4, %%tmm0\n\t" OP " %%tmm7, %%tmm4, %%tmm1\n\t"                   \
      OP " %%tmm6, %%tmm5, %%tmm2\n\t" OP " %%tmm7, %%tmm5, %%tmm3\n\t"                            \
      "dec %[n]\n\t"                                                                               \
      "jnz 1b\n\t"                                                                                 \
      : [n] "+r"(n)                                                                                \
      : [z] "r"(kZeroTile), [s] "r"(stride)                                                        \
      : "cc", "memory")

namespace ffvo {
namespace peak_detail {

int64_t peak_loop_avx512_bf16(int64_t iters);
int64_t peak_loop_amx_bf16(int64_t iters);
int64_t peak_loop_amx_int8(int64_t iters);

namespace {
alignas(64) const uint8_t kZeroTile[1024] = {};  // one 16 x 64-byte tile
}  // namespace

int64_t peak_loop_avx512_bf16(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const uint32_t a_bits = 0x3f803f80u, b_bits = 0x3a833a83u;  // bf16 pairs (1, 1), (1e-3, 1e-3)
  FFVO_PEAK_ZMM(FFVO_BF16);
  return iters * 24;
}

int64_t peak_loop_amx_bf16(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const int64_t stride = 64;
  amx::configure_tiles();
  FFVO_PEAK_AMX("tdpbf16ps");
  amx::release_tiles();
  return iters * 4;
}

int64_t peak_loop_amx_int8(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const int64_t stride = 64;
  amx::configure_tiles();
  FFVO_PEAK_AMX("tdpbusd");
  amx::release_tiles();
  return iters * 4;
}

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_PEAK_AMX
#undef FFVO_BF16
#undef FFVO_PEAK_ZMM
#undef FFVO_ZERO
#undef FFVO_EACH24
