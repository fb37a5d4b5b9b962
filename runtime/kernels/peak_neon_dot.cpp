// NEON dot-product peak loop (ffvo/runtime/peak.h), FEAT_DotProd: sdot v.4s (four s8 x s8
// products per s32 lane) on 24 independent accumulators v8-v31, the inputs in v0 / v1. Inline
// assembly with no memory access in the loop (peak_asm_neon.h); returns the instructions
// retired. Nothing from the standard library or shared inline code here (isa_local.h).
#include "peak_asm_neon.h"

#define FFVO_SDOT(r) "sdot v" r ".4s, v0.16b, v1.16b\n\t"

namespace ffvo {
namespace peak_detail {

FFVO_PEAK_FN(peak_loop_neon_sdot, 24,
             FFVO_PEAK_V("4s", 0x01020304u, 0x05fa07f8u, FFVO_PEAK_EACH24(FFVO_SDOT)))

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_SDOT
