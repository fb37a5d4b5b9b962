// NEON fp16 peak loop (ffvo/runtime/peak.h), FEAT_FP16: fmla v.8h (eight fp16 multiply-adds,
// fp16 accumulation: the f16 GEMM kernel's instruction) on 24 independent accumulators v8-v31,
// the inputs in v0 / v1. Inline assembly with no memory access in the loop (peak_asm_neon.h);
// returns the instructions retired. Nothing from the standard library or shared inline code
// here (isa_local.h).
#include "peak_asm_neon.h"

#define FFVO_FMA16(r) "fmla v" r ".8h, v0.8h, v1.8h\n\t"

namespace ffvo {
namespace peak_detail {

// fp16 1e-3 and 0.999 (dup .8h takes the low 16 bits): the sums saturate at a finite value.
FFVO_PEAK_FN(peak_loop_neon_fp16, 24,
             FFVO_PEAK_V("8h", 0x1419u, 0x3bfeu, FFVO_PEAK_EACH24(FFVO_FMA16)))

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_FMA16
