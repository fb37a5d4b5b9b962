// Internal, macros only: what the peak loops (ffvo/runtime/peak.h) of every architecture share;
// peak_asm_x86.h and peak_asm_neon.h add the asm statements. No functions or templates here
// (a per-ISA file must not instantiate shared inline code: isa_local.h).
#pragma once
#include <stdint.h>

// X(r) once per accumulator register 8 ... 31 (zmm8-zmm31, v8-v31).
#define FFVO_PEAK_EACH24(X)                                                                        \
  X("8") X("9") X("10") X("11") X("12") X("13") X("14") X("15") X("16") X("17") X("18")            \
  X("19") X("20") X("21") X("22") X("23") X("24") X("25") X("26") X("27") X("28") X("29")          \
  X("30") X("31")

// Defines the entry point int64_t NAME(int64_t iters) (inside namespace ffvo::peak_detail): for
// iters >= 1 it runs LOOP, an asm statement that counts the local `n` down from iters to 0, and
// returns iters * OPS, the instructions the peak counts; 0 otherwise.
#define FFVO_PEAK_FN(NAME, OPS, LOOP)                                                              \
  int64_t NAME(int64_t iters);                                                                     \
  int64_t NAME(int64_t iters) {                                                                    \
    if (iters < 1) return 0;                                                                       \
    int64_t n = iters;                                                                             \
    LOOP;                                                                                          \
    return iters * (OPS);                                                                          \
  }
