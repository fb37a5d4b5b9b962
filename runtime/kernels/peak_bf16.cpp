// AVX512-BF16 and AMX peak loops (ffvo/runtime/peak.h). vdpbf16ps (bf16 pairs, f32 sums) on
// 24 independent zmm accumulators, the inputs in zmm0 / zmm1; TDPBF16PS and TDPBUSD on four
// independent accumulator tiles (the 2 x 2 block of the AMX kernels), the A and B tiles loaded
// once from a zero buffer, so the loops touch registers and tiles only. Inline assembly (the
// AMX instructions need no compiler flag; peak_asm_x86.h); callers check the CPU (AMX: also
// amx_tiles_permitted()). Each returns the instructions retired. Nothing from the standard
// library or shared inline code here (isa_local.h; amx_tiles.h is internal-linkage).
#include "amx_tiles.h"
#include "peak_asm_x86.h"

#define FFVO_BF16(r) "vdpbf16ps %%zmm1, %%zmm0, %%zmm" r "\n\t"
// Tiles configured; four accumulator tiles tmm0-3 += A (tmm4 / tmm5) x B (tmm6 / tmm7), n
// times; tiles released.
#define FFVO_PEAK_AMX(OP)                                                                          \
  amx::configure_tiles();                                                                          \
  __asm__ volatile(                                                                                \
      "tilezero %%tmm0\n\t"                                                                        \
      "tilezero %%tmm1\n\t"                                                                        \
      "tilezero %%tmm2\n\t"                                                                        \
      "tilezero %%tmm3\n\t"                                                                        \
      "tileloadd (%[z],%[s],1), %%tmm4\n\t"                                                        \
      "tileloadd (%[z],%[s],1), %%tmm5\n\t"                                                        \
      "tileloadd (%[z],%[s],1), %%tmm6\n\t"                                                        \
      "tileloadd (%[z],%[s],1), %%tmm7\n\t"                                                        \
      "1:\n\t" OP " %%tmm6, %%tmm4, %%tmm0\n\t" OP " %%tmm7, %%tmm4, %%tmm1\n\t"                   \
      OP " %%tmm6, %%tmm5, %%tmm2\n\t" OP " %%tmm7, %%tmm5, %%tmm3\n\t"                            \
      "dec %[n]\n\t"                                                                               \
      "jnz 1b\n\t"                                                                                 \
      : [n] "+r"(n)                                                                                \
      : [z] "r"(kZeroTile), [s] "r"(int64_t(64))                                                   \
      : "cc", "memory");                                                                           \
  amx::release_tiles()

namespace ffvo {
namespace peak_detail {

namespace {
alignas(64) const uint8_t kZeroTile[1024] = {};  // one 16 x 64-byte tile
}  // namespace

// bf16 pairs (1, 1), (1e-3, 1e-3).
FFVO_PEAK_FN(peak_loop_avx512_bf16, 24, FFVO_PEAK_ZMM(0x3f803f80u, 0x3a833a83u, FFVO_BF16))
FFVO_PEAK_FN(peak_loop_amx_bf16, 4, FFVO_PEAK_AMX("tdpbf16ps"))
FFVO_PEAK_FN(peak_loop_amx_int8, 4, FFVO_PEAK_AMX("tdpbusd"))

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_PEAK_AMX
#undef FFVO_BF16
