// The in-process peak loops (ffvo/runtime/peak.h): every loop this CPU can run gives a positive
// finite rate, the other architecture's loops are never available, and the kind picked for the
// active GEMM / attention kernels is one that runs here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/peak.h"

using namespace ffvo;

namespace {

bool is_arm_kind(PeakKind k) {
  return k == PeakKind::NeonFma32 || k == PeakKind::NeonS8 || k == PeakKind::NeonSdot ||
         k == PeakKind::NeonFp16;
}

}  // namespace

TEST(Peak, AvailableLoopsMeasurePositiveFiniteRates) {
  int available = 0;
  for (int i = 0; i < kPeakKindCount; ++i) {
    const PeakKind k = PeakKind(i);
    EXPECT_GT(peak_ops_per_instr(k), 0.0) << peak_kind_name(k);
    if (!peak_available(k)) {
      EXPECT_EQ(run_peak_loop(k, 100), 0.0) << peak_kind_name(k);
      EXPECT_EQ(measure_peak(k, 1, 0.01), 0.0) << peak_kind_name(k);
      continue;
    }
    ++available;
    const double ops = run_peak_loop(k, 100);  // counted per instruction, so exactly linear
    EXPECT_GT(ops, 0.0) << peak_kind_name(k);
    EXPECT_DOUBLE_EQ(run_peak_loop(k, 200), 2 * ops) << peak_kind_name(k);
    for (int threads : {1, 2}) {
      const double g = measure_peak(k, threads, 0.01);
      std::printf("peak %-16s %-50s %d thread(s): %.1f G/s\n", peak_kind_name(k),
                  peak_kind_instructions(k), threads, g);
      EXPECT_TRUE(std::isfinite(g)) << peak_kind_name(k);
      EXPECT_GT(g, 0.0) << peak_kind_name(k);
    }
  }
  EXPECT_GE(available, 1);  // the baseline loop (SSE2 / NEON) runs on every CPU
}

TEST(Peak, OtherArchitectureIsNeverAvailable) {
  for (int i = 0; i < kPeakKindCount; ++i) {
    const PeakKind k = PeakKind(i);
#if defined(__aarch64__)
    const bool other_arch = !is_arm_kind(k);
#else
    const bool other_arch = is_arm_kind(k);
#endif
    if (other_arch) {
      EXPECT_FALSE(peak_available(k)) << peak_kind_name(k);
    }
  }
#if defined(__x86_64__)
  EXPECT_TRUE(peak_available(PeakKind::Sse2F32));
  EXPECT_EQ(peak_available(PeakKind::Avx2Fma32), detected_isa() >= Isa::Avx2);
  EXPECT_EQ(peak_available(PeakKind::Avx512Vnni), detected_isa() >= Isa::Vnni);
#elif defined(__aarch64__)
  EXPECT_TRUE(peak_available(PeakKind::NeonFma32));
  EXPECT_EQ(peak_available(PeakKind::NeonSdot), detected_isa() >= Isa::NeonDot);
#endif
}

TEST(Peak, NamesRoundTrip) {
  for (int i = 0; i < kPeakKindCount; ++i) {
    PeakKind k;
    ASSERT_TRUE(parse_peak_kind(peak_kind_name(PeakKind(i)), &k)) << i;
    EXPECT_EQ(int(k), i);
    EXPECT_GT(std::strlen(peak_kind_instructions(PeakKind(i))), 0u);
  }
  PeakKind k;
  EXPECT_FALSE(parse_peak_kind("avx1024_fma", &k));
  EXPECT_FALSE(parse_peak_kind(nullptr, &k));
}

TEST(Peak, KernelsMapToAvailableKinds) {
  for (WeightType t : {WeightType::F32, WeightType::F16, WeightType::BF16, WeightType::S8}) {
    const PeakKind k = peak_for_gemm(t);
    std::printf("gemm %s: %s -> %s\n", weight_type_name(t), gemm_kernel_name(t), peak_kind_name(k));
    EXPECT_TRUE(peak_available(k)) << gemm_kernel_name(t) << " -> " << peak_kind_name(k);
  }
  for (AttnPrecision p : {AttnPrecision::F32, AttnPrecision::BF16}) {
    const PeakKind k = peak_for_attention(p);
    EXPECT_TRUE(peak_available(k)) << attention_kernel_name(p) << " -> " << peak_kind_name(k);
  }
  // The name map itself, on the kernels of every level (independent of this CPU).
#if defined(__x86_64__)
  EXPECT_EQ(peak_for_kernel("gemm_u8s8_s32_32x32c4_amx"), PeakKind::AmxInt8);
  EXPECT_EQ(peak_for_kernel("flash_bf16_amx"), PeakKind::AmxBf16);
  EXPECT_EQ(peak_for_kernel("gemm_u8s8_s32_6x64c4_vnni"), PeakKind::Avx512Vnni);
  EXPECT_EQ(peak_for_kernel("gemm_bf16_f32_6x64k2_avx512bf16"), PeakKind::Avx512Bf16);
  EXPECT_EQ(peak_for_kernel("flash_bf16_vdpbf16ps"), PeakKind::Avx512Bf16);
  EXPECT_EQ(peak_for_kernel("gemm_u8s8_s32_6x32c4_avx512_madd16"), PeakKind::Avx512S16);
  EXPECT_EQ(peak_for_kernel("gemm_f32_bf16w_6x64k2_avx512"), PeakKind::Avx512Fma32);
  EXPECT_EQ(peak_for_kernel("flash_f32_avx512_bf16rounded"), PeakKind::Avx512Fma32);
  EXPECT_EQ(peak_for_kernel("gemm_u8s8_s32_6x16c4_avx2_maddubs"), PeakKind::Avx2U8S8);
  EXPECT_EQ(peak_for_kernel("gemm_u8s8_s32_6x8c4_avx2_madd16"), PeakKind::Avx2S16);
  EXPECT_EQ(peak_for_kernel("gemm_f32_f16w_6x16_avx2"), PeakKind::Avx2Fma32);
  EXPECT_EQ(peak_for_kernel("flash_f32_avx2"), PeakKind::Avx2Fma32);
  EXPECT_EQ(peak_for_kernel("gemm_f32_f32_1x64_generic"), PeakKind::Sse2F32);
  EXPECT_EQ(peak_for_kernel("reference"), PeakKind::Sse2F32);
#elif defined(__aarch64__)
  EXPECT_EQ(peak_for_kernel("gemm_u8s8_s32_4x16c4_neon_dot"), PeakKind::NeonSdot);
  EXPECT_EQ(peak_for_kernel("gemm_f16_f16w_4x32_fp16acc_neon_fp16"), PeakKind::NeonFp16);
  EXPECT_EQ(peak_for_kernel("gemm_u8s8_s32_4x8c4_neon"), PeakKind::NeonS8);
  EXPECT_EQ(peak_for_kernel("gemm_f32_bf16w_4x16k2_neon"), PeakKind::NeonFma32);
  EXPECT_EQ(peak_for_kernel("flash_f32_neon"), PeakKind::NeonFma32);
  EXPECT_EQ(peak_for_kernel("gemm_f32_f32_1x64_generic"), PeakKind::NeonFma32);
#endif
}
