// Internal, macros only: the aarch64 peak-loop scaffolding (inputs, accumulator zeroing, the
// loop, operands and clobbers) of peak_neon.cpp, peak_neon_dot.cpp and peak_neon_fp16.cpp; each
// of them names its instruction(s) and entry points. Inline assembly with no memory access in
// the loop. No functions or templates here (isa_local.h).
#pragma once
#include "peak_asm.h"

#define FFVO_PEAK_ZERO_V(r) "movi v" r ".16b, #0\n\t"
// The asm statement: v0 / v1 every lane of arrangement T ("4s", "8h") a copy of A / B (32-bit
// patterns; "8h" takes their low 16 bits), v8-v31 zeroed, then BODY n times.
#define FFVO_PEAK_V(T, A, B, BODY)                                                                 \
  __asm__ volatile(                                                                                \
      "dup v0." T ", %w[a]\n\t"                                                                    \
      "dup v1." T ", %w[b]\n\t" FFVO_PEAK_EACH24(FFVO_PEAK_ZERO_V)                                 \
      "1:\n\t" BODY                                                                                \
      "subs %[n], %[n], #1\n\t"                                                                    \
      "b.ne 1b\n\t"                                                                                \
      : [n] "+r"(n)                                                                                \
      : [a] "r"(uint32_t(A)), [b] "r"(uint32_t(B))                                                 \
      : "v0", "v1", "v2", "v3", "v4", "v5", "v6", "v7", "v8", "v9", "v10", "v11", "v12",           \
        "v13", "v14", "v15", "v16", "v17", "v18", "v19", "v20", "v21", "v22", "v23", "v24",        \
        "v25", "v26", "v27", "v28", "v29", "v30", "v31", "cc")
