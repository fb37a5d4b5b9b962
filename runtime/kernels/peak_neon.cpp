// NEON peak loops (ffvo/runtime/peak.h), every aarch64 CPU: fmla v.4s on 24 independent
// accumulators v8-v31; smull (s8 x s8 -> s16, the plain-NEON int8 kernel's multiply) into 12
// temporaries v8-v19, then sadalp (pairwise add-accumulate into s32) into 12 accumulators
// v20-v31, so that in-order cores (Cortex-A53/A55) also find the products ready. The inputs in
// v0 / v1. Inline assembly with no memory access in the loop; each returns the instructions
// the peak counts. Nothing from the standard library or shared inline code here (isa_local.h).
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
#define FFVO_FMA(r) "fmla v" r ".4s, v0.4s, v1.4s\n\t"
#define FFVO_SMULL(r) "smull v" r ".8h, v0.8b, v1.8b\n\t"
#define FFVO_SADALP(t, r) "sadalp v" r ".4s, v" t ".8h\n\t"
#define FFVO_S8_BODY                                                                               \
  FFVO_SMULL("8") FFVO_SMULL("9") FFVO_SMULL("10") FFVO_SMULL("11") FFVO_SMULL("12")               \
  FFVO_SMULL("13") FFVO_SMULL("14") FFVO_SMULL("15") FFVO_SMULL("16") FFVO_SMULL("17")             \
  FFVO_SMULL("18") FFVO_SMULL("19")                                                                \
  FFVO_SADALP("8", "20") FFVO_SADALP("9", "21") FFVO_SADALP("10", "22")                            \
  FFVO_SADALP("11", "23") FFVO_SADALP("12", "24") FFVO_SADALP("13", "25")                          \
  FFVO_SADALP("14", "26") FFVO_SADALP("15", "27") FFVO_SADALP("16", "28")                          \
  FFVO_SADALP("17", "29") FFVO_SADALP("18", "30") FFVO_SADALP("19", "31")

namespace ffvo {
namespace peak_detail {

int64_t peak_loop_neon_fma32(int64_t iters);
int64_t peak_loop_neon_s8(int64_t iters);

int64_t peak_loop_neon_fma32(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const uint32_t a_bits = 0x3a83126fu, b_bits = 0x3f7fbe77u;  // 1e-3f, 0.999f: sums stay finite
  FFVO_PEAK_V(FFVO_EACH24(FFVO_FMA));
  return iters * 24;
}

int64_t peak_loop_neon_s8(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const uint32_t a_bits = 0x01020304u, b_bits = 0x05fa07f8u;
  FFVO_PEAK_V(FFVO_S8_BODY);
  return iters * 12;  // smull
}

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_S8_BODY
#undef FFVO_SADALP
#undef FFVO_SMULL
#undef FFVO_FMA
#undef FFVO_PEAK_V
#undef FFVO_ZERO
#undef FFVO_EACH24
