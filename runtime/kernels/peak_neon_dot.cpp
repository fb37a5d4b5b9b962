// NEON dot-product peak loop (ffvo/runtime/peak.h), FEAT_DotProd: sdot v.4s (four s8 x s8
// products per s32 lane) on 24 independent accumulators v8-v31, the inputs in v0 / v1. Inline
// assembly with no memory access in the loop; returns the instructions retired. Nothing from
// the standard library or shared inline code here (isa_local.h).
#include <stdint.h>

// X(r) once per accumulator register v8 ... v31.
#define FFVO_EACH24(X)                                                                             \
  X("8") X("9") X("10") X("11") X("12") X("13") X("14") X("15") X("16") X("17") X("18")            \
  X("19") X("20") X("21") X("22") X("23") X("24") X("25") X("26") X("27") X("28") X("29")          \
  X("30") X("31")
#define FFVO_ZERO(r) "movi v" r ".16b, #0\n\t"
// v0, v1: the inputs, each lane a copy of a 32-bit (or 16-bit) pattern.
#define FFVO_PEAK_V(BODY)                                                                          \
  __asm__ volatile(                                                                                \
      "dup v0.4s, %w[a]\n\t"                                                                       \
      "dup v1.4s, %w[b]\n\t" FFVO_EACH24(FFVO_ZERO)                                                \
      "1:\n\t" BODY                                                                                \
      "subs %[n], %[n], #1\n\t"                                                                    \
      "b.ne 1b\n\t"                                                                                \
      : [n] "+r"(n)                                                                                \
      : [a] "r"(a_bits), [b] "r"(b_bits)                                                           \
      : "v0", "v1", "v2", "v3", "v4", "v5", "v6", "v7", "v8", "v9", "v10", "v11", "v12",           \
        "v13", "v14", "v15", "v16", "v17", "v18", "v19", "v20", "v21", "v22", "v23", "v24",        \
        "v25", "v26", "v27", "v28", "v29", "v30", "v31", "cc")
#define FFVO_SDOT(r) "sdot v" r ".4s, v0.16b, v1.16b\n\t"

namespace ffvo {
namespace peak_detail {

int64_t peak_loop_neon_sdot(int64_t iters);

int64_t peak_loop_neon_sdot(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const uint32_t a_bits = 0x01020304u, b_bits = 0x05fa07f8u;
  FFVO_PEAK_V(FFVO_EACH24(FFVO_SDOT));
  return iters * 24;
}

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_SDOT
#undef FFVO_PEAK_V
#undef FFVO_ZERO
#undef FFVO_EACH24
