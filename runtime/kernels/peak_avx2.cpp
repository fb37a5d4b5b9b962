// AVX2 peak loops (ffvo/runtime/peak.h): 12 independent ymm accumulators of the 16 registers;
// the other four hold the two inputs, the int16 ones vector and one product temporary (written
// afresh by each sequence, so register renaming keeps the sequences independent). Inline
// assembly with no memory access in the loop; each returns the instructions the peak counts.
// Nothing from the standard library or shared inline code here (runtime/kernels/isa_local.h).
#include <stdint.h>

// X(r) once per accumulator register ymm4 ... ymm15.
#define FFVO_EACH12(X)                                                                             \
  X("4") X("5") X("6") X("7") X("8") X("9") X("10") X("11") X("12") X("13") X("14") X("15")
#define FFVO_ZERO(r) "vpxor %%ymm" r ", %%ymm" r ", %%ymm" r "\n\t"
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
// ymm0, ymm1: the inputs broadcast from 32-bit patterns; ymm2: sixteen int16 ones.
#define FFVO_PEAK_YMM(BODY)                                                                        \
  __asm__ volatile(                                                                                \
      "vmovd %k[a], %%xmm0\n\t"                                                                    \
      "vpbroadcastd %%xmm0, %%ymm0\n\t"                                                            \
      "vmovd %k[b], %%xmm1\n\t"                                                                    \
      "vpbroadcastd %%xmm1, %%ymm1\n\t"                                                            \
      "vpcmpeqw %%ymm2, %%ymm2, %%ymm2\n\t"                                                        \
      "vpsrlw $15, %%ymm2, %%ymm2\n\t" FFVO_EACH12(FFVO_ZERO)                                      \
      "1:\n\t" FFVO_EACH12(BODY)                                                                   \
      "dec %[n]\n\t"                                                                               \
      "jnz 1b\n\t"                                                                                 \
      "vzeroupper\n\t"                                                                             \
      : [n] "+r"(n)                                                                                \
      : [a] "r"(a_bits), [b] "r"(b_bits)                                                           \
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9",            \
        "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "xmm15", "cc")

namespace ffvo {
namespace peak_detail {

int64_t peak_loop_avx2_fma32(int64_t iters);
int64_t peak_loop_avx2_u8s8(int64_t iters);
int64_t peak_loop_avx2_s16(int64_t iters);

int64_t peak_loop_avx2_fma32(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const uint32_t a_bits = 0x3a83126fu, b_bits = 0x3f7fbe77u;  // 1e-3f, 0.999f: sums stay finite
  FFVO_PEAK_YMM(FFVO_FMA);
  return iters * 12;
}

int64_t peak_loop_avx2_u8s8(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const uint32_t a_bits = 0x01020304u, b_bits = 0x05060708u;
  FFVO_PEAK_YMM(FFVO_U8S8);
  return iters * 12;  // vpmaddubsw
}

int64_t peak_loop_avx2_s16(int64_t iters) {
  if (iters < 1) return 0;
  int64_t n = iters;
  const uint32_t a_bits = 0x00020003u, b_bits = 0xfffb0007u;
  FFVO_PEAK_YMM(FFVO_S16);
  return iters * 12;  // vpmaddwd
}

}  // namespace peak_detail
}  // namespace ffvo

#undef FFVO_PEAK_YMM
#undef FFVO_S16
#undef FFVO_U8S8
#undef FFVO_FMA
#undef FFVO_ZERO
#undef FFVO_EACH12
