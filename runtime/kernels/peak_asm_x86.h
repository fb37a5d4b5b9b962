// Internal, macros only: the x86 peak-loop scaffolding (accumulator zeroing, the loop, operands
// and clobbers) of peak_avx2.cpp, peak_avx512.cpp, peak_vnni.cpp and peak_bf16.cpp; each of
// them names its instruction(s) and entry points. Inline assembly with no memory access in the
// loop. No functions or templates here (isa_local.h).
#pragma once
#include "peak_asm.h"

// X(r) once per AVX2 accumulator register ymm4 ... ymm15.
#define FFVO_PEAK_EACH12(X)                                                                        \
  X("4") X("5") X("6") X("7") X("8") X("9") X("10") X("11") X("12") X("13") X("14") X("15")
#define FFVO_PEAK_XMM0_15                                                                          \
  "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10",         \
      "xmm11", "xmm12", "xmm13", "xmm14", "xmm15"
#define FFVO_PEAK_XMM16_31                                                                         \
  "xmm16", "xmm17", "xmm18", "xmm19", "xmm20", "xmm21", "xmm22", "xmm23", "xmm24", "xmm25",        \
      "xmm26", "xmm27", "xmm28", "xmm29", "xmm30", "xmm31"

// The asm statement: SETUP (inputs, accumulators zeroed), then the loop, OP(r) once per
// accumulator register of EACH, n times. A, B: the 32-bit input patterns (%k[a], %k[b]);
// the clobbers follow.
#define FFVO_PEAK_X86_ASM(SETUP, EACH, OP, A, B, ...)                                             \
  __asm__ volatile(SETUP "1:\n\t" EACH(OP)                                                         \
                   "dec %[n]\n\t"                                                                  \
                   "jnz 1b\n\t"                                                                    \
                   "vzeroupper\n\t"                                                                \
                   : [n] "+r"(n)                                                                   \
                   : [a] "r"(uint32_t(A)), [b] "r"(uint32_t(B))                                    \
                   : __VA_ARGS__)

// AVX2, 12 accumulators ymm4-ymm15: ymm0 / ymm1 the inputs broadcast from A / B, ymm2 sixteen
// int16 ones, ymm3 free for a product temporary.
#define FFVO_PEAK_ZERO_YMM(r) "vpxor %%ymm" r ", %%ymm" r ", %%ymm" r "\n\t"
#define FFVO_PEAK_YMM_SETUP                                                                        \
  "vmovd %k[a], %%xmm0\n\t"                                                                        \
  "vpbroadcastd %%xmm0, %%ymm0\n\t"                                                                \
  "vmovd %k[b], %%xmm1\n\t"                                                                        \
  "vpbroadcastd %%xmm1, %%ymm1\n\t"                                                                \
  "vpcmpeqw %%ymm2, %%ymm2, %%ymm2\n\t"                                                            \
  "vpsrlw $15, %%ymm2, %%ymm2\n\t" FFVO_PEAK_EACH12(FFVO_PEAK_ZERO_YMM)
#define FFVO_PEAK_YMM(A, B, OP)                                                                    \
  FFVO_PEAK_X86_ASM(FFVO_PEAK_YMM_SETUP, FFVO_PEAK_EACH12, OP, A, B, FFVO_PEAK_XMM0_15, "cc")

// AVX-512, 24 accumulators zmm8-zmm31: zmm0 / zmm1 the inputs broadcast from A / B, zmm2 free
// for a product temporary.
#define FFVO_PEAK_ZERO_ZMM(r) "vpxord %%zmm" r ", %%zmm" r ", %%zmm" r "\n\t"
#define FFVO_PEAK_ZMM_SETUP                                                                        \
  "vpbroadcastd %k[a], %%zmm0\n\t"                                                                 \
  "vpbroadcastd %k[b], %%zmm1\n\t" FFVO_PEAK_EACH24(FFVO_PEAK_ZERO_ZMM)
#define FFVO_PEAK_ZMM(A, B, OP)                                                                    \
  FFVO_PEAK_X86_ASM(FFVO_PEAK_ZMM_SETUP, FFVO_PEAK_EACH24, OP, A, B, FFVO_PEAK_XMM0_15,           \
                    FFVO_PEAK_XMM16_31, "cc")
