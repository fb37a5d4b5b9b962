// AVX2 peak loops (ffvo/runtime/peak.h): 12 independent ymm accumulators of the 16 registers;
// the other four hold the two inputs, the int16 ones vector and one product temporary (written
// afresh by each sequence, so register renaming keeps the sequences independent). Inline
// assembly with no memory access in the loop (peak_asm_x86.h); each returns the instructions
// the peak counts. Nothing from the standard library or shared inline code here
// (runtime/kernels/isa_local.h).
#include "peak_asm_x86.h"

// acc += a * b.
#define FFVO_FMA(r) "vfmadd231ps %%ymm1, %%ymm0, %%ymm" r "\n\t"
// t = vpmaddubsw(a u8, b s8) (int16 pair sums); t = vpmaddwd(t, ones) (int32); acc += t.
#define FFVO_U8S8(r)                                                                               \
  "vpmaddubsw %%ymm1, %%ymm0, %%ymm3\n\t"                                                          \
  "vpmaddwd %%ymm2, %%ymm3, %%ymm3\n\t"                                                            \
  "vpaddd %%ymm3, %%ymm" r ", %%ymm" r "\n\t"
// t = vpmaddwd(a s16, b s16) (int32 pair sums); acc += t.
#define FFVO_S16(r)                                                                                \
  "vpmaddwd %%ymm1, %%ymm0, %%ymm3\n\t"                                                            \
  "vpaddd %%ymm3, %%ymm" r ", %%ymm" r "\n\t"

namespace ffvo {
namespace peak_detail {

// 1e-3f, 0.999f: the sums stay finite.
FFVO_PEAK_FN(peak_loop_avx2_fma32, 12, FFVO_PEAK_YMM(0x3a83126fu, 0x3f7fbe77u, FFVO_FMA))
// Counts the vpmaddubsw.
FFVO_PEAK_FN(peak_loop_avx2_u8s8, 12, FFVO_PEAK_YMM(0x01020304u, 0x05060708u, FFVO_U8S8))
// Counts the vpmaddwd.
FFVO_PEAK_FN(peak_loop_avx2_s16, 12, FFVO_PEAK_YMM(0x00020003u, 0xfffb0007u, FFVO_S16))

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_S16
#undef FFVO_U8S8
#undef FFVO_FMA
