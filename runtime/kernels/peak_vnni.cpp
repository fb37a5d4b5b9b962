// AVX512-VNNI peak loop (ffvo/runtime/peak.h): vpdpbusd (u8 x s8, four products per int32
// lane) on 24 independent zmm accumulators, the inputs in zmm0 / zmm1. Inline assembly with no
// memory access in the loop; returns the instructions retired. Nothing from the standard
// library or shared inline code here (isa_local.h).
#include <stdint.h>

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
#define FFVO_VNNI(r) "vpdpbusd %%zmm1, %%zmm0, %%zmm" r "\n\t"

namespace ffvo {
namespace peak_detail {

int64_t peak_loop_avx512_vnni(int64_t iters);

int64_t peak_loop_avx512_vnni(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const uint32_t a_bits = 0x01020304u, b_bits = 0x05060708u;
  FFVO_PEAK_ZMM(FFVO_VNNI);
  return iters * 24;
}

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_VNNI
#undef FFVO_PEAK_ZMM
#undef FFVO_ZERO
#undef FFVO_EACH24
