// AVX512-VNNI peak loop (ffvo/runtime/peak.h): vpdpbusd (u8 x s8, four products per int32
// lane) on 24 independent zmm accumulators, the inputs in zmm0 / zmm1. Inline assembly with no
// memory access in the loop (peak_asm_x86.h); returns the instructions retired. Nothing from
// the standard library or shared inline code here (isa_local.h).
#include "peak_asm_x86.h"

#define FFVO_VNNI(r) "vpdpbusd %%zmm1, %%zmm0, %%zmm" r "\n\t"

namespace ffvo {
namespace peak_detail {

FFVO_PEAK_FN(peak_loop_avx512_vnni, 24, FFVO_PEAK_ZMM(0x01020304u, 0x05060708u, FFVO_VNNI))

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_VNNI
