// AVX-512 peak loops (ffvo/runtime/peak.h): 24 independent zmm accumulators (enough for
// latency x ports on current cores), the inputs in zmm0 / zmm1, one product temporary in zmm2
// (written afresh by each sequence: register renaming keeps the sequences independent).
// Inline assembly with no memory access in the loop (peak_asm_x86.h); each returns the
// instructions the peak counts. Nothing from the standard library or shared inline code here
// (isa_local.h).
#include "peak_asm_x86.h"

// acc += a * b.
#define FFVO_FMA(r) "vfmadd231ps %%zmm1, %%zmm0, %%zmm" r "\n\t"
// t = vpmaddwd(a s16, b s16) (int32 pair sums); acc += t.
#define FFVO_S16(r)                                                                                \
  "vpmaddwd %%zmm1, %%zmm0, %%zmm2\n\t"                                                            \
  "vpaddd %%zmm2, %%zmm" r ", %%zmm" r "\n\t"

namespace ffvo {
namespace peak_detail {

// 1e-3f, 0.999f: the sums stay finite.
FFVO_PEAK_FN(peak_loop_avx512_fma32, 24, FFVO_PEAK_ZMM(0x3a83126fu, 0x3f7fbe77u, FFVO_FMA))
// Counts the vpmaddwd.
FFVO_PEAK_FN(peak_loop_avx512_s16, 24, FFVO_PEAK_ZMM(0x00020003u, 0xfffb0007u, FFVO_S16))

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_S16
#undef FFVO_FMA
