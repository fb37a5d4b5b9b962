// NEON peak loops (ffvo/runtime/peak.h), every aarch64 CPU: fmla v.4s on 24 independent
// accumulators v8-v31; smull (s8 x s8 -> s16, the plain-NEON int8 kernel's multiply) into 12
// temporaries v8-v19, then sadalp (pairwise add-accumulate into s32) into 12 accumulators
// v20-v31, so that in-order cores (Cortex-A53/A55) also find the products ready. The inputs in
// v0 / v1. Inline assembly with no memory access in the loop (peak_asm_neon.h); each returns
// the instructions the peak counts. Nothing from the standard library or shared inline code
// here (isa_local.h).
#include "peak_asm_neon.h"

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

// 1e-3f, 0.999f: the sums stay finite.
FFVO_PEAK_FN(peak_loop_neon_fma32, 24,
             FFVO_PEAK_V("4s", 0x3a83126fu, 0x3f7fbe77u, FFVO_PEAK_EACH24(FFVO_FMA)))
// Counts the smull.
FFVO_PEAK_FN(peak_loop_neon_s8, 12, FFVO_PEAK_V("4s", 0x01020304u, 0x05fa07f8u, FFVO_S8_BODY))

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_S8_BODY
#undef FFVO_SADALP
#undef FFVO_SMULL
#undef FFVO_FMA
