// aarch64 only: the opt-in fp16-arithmetic GEMM (gemm_f16_4x32_neon_fp16.cpp) against a double
// reference and its documented error bound, and the ISA chain rules of cpu.h on Arm. The
// dispatched NEON kernels (f32, int8 SDOT / SMULL) are covered by test_gemm.cpp, which ctest
// runs at every aarch64 level. On x86 this file has no tests.
#include <gtest/gtest.h>

#if defined(__aarch64__)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/gemm.h"
#include "ffvo/runtime/half.h"
#include "gemm_kernels_neon.h"

using namespace ffvo;
using namespace ffvo::gemm_detail;

TEST(IsaArm, ChainsDoNotMix) {
  EXPECT_TRUE(Isa::NeonFp16 >= Isa::Neon);
  EXPECT_TRUE(Isa::Neon >= Isa::Generic);
  EXPECT_FALSE(Isa::NeonFp16 >= Isa::Avx2);  // x86 dispatch lines never fire on Arm
  EXPECT_FALSE(Isa::Avx2 >= Isa::Neon);
  EXPECT_FALSE(Isa::Neon < Isa::Bf16);
  Isa v;
  ASSERT_TRUE(parse_isa("neon_dot", &v));
  EXPECT_EQ(v, Isa::NeonDot);
  EXPECT_TRUE(detected_isa() >= Isa::Neon);  // Advanced SIMD is baseline on aarch64
  // A cap of the other chain caps nothing (tests call set_max_isa(Isa::Bf16) as "no cap").
  const Isa saved = active_isa();
  set_max_isa(Isa::Bf16);
  EXPECT_EQ(active_isa(), saved);
  set_max_isa(Isa::Generic);
  EXPECT_EQ(active_isa(), Isa::Generic);
  set_max_isa(Isa::NeonFp16);
  EXPECT_EQ(active_isa(), saved);
}

TEST(GemmNeonFp16, WithinDocumentedBound) {
  if (!cpu_features().neon_fp16) GTEST_SKIP() << "CPU has no fp16 arithmetic";
  GemmKernel kern;
  gemm_kernel_f16_fp16arith_neon(&kern);
  const double u = std::ldexp(1.0, -11), n = kF16Block + 1;
  const double gamma = n * u / (1 - n * u);  // the bound in gemm_f16_4x32_neon_fp16.cpp
  struct Shape { int64_t m, n, k; };
  const Shape shapes[] = {{1, 1, 1}, {5, 67, 588}, {13, 61, 127}, {6, 130, 16}, {3, 129, 17},
                          {7, 64, 1031}, {2, 5, 6}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uw(-1.0f, 1.0f), ua(-2.0f, 2.0f);
  double worst = 0;
  for (const Shape& s : shapes) {
    std::vector<uint16_t> w(size_t(s.n * s.k));
    std::vector<float> bias(size_t(s.n)), a(size_t(s.m * (s.k + 3))), c(size_t(s.m * s.n), -7.0f);
    for (auto& x : w) x = f32_to_f16(uw(rng));
    for (auto& x : bias) x = uw(rng);
    for (auto& x : a) x = ua(rng);
    const PackedLinear L = pack_linear(WeightType::F16, w.data(), s.n, s.k, nullptr, bias.data(), nullptr);
    GemmArgs g;
    g.a = a.data();
    g.lda = s.k + 3;
    g.k = s.k;
    g.n = s.n;
    g.w = L.data();
    g.panel_bytes = L.panel_bytes();
    g.c = c.data();
    g.ldc = s.n;
    for (int64_t p = 0; p < L.n_panels(); ++p) kern.fn(g, p, 0, s.m);
    for (int64_t i = 0; i < s.m; ++i)
      for (int64_t j = 0; j < s.n; ++j) {
        double ref = bias[size_t(j)], mag = std::fabs(bias[size_t(j)]);
        for (int64_t k = 0; k < s.k; ++k) {
          const double pr = double(a[size_t(i * g.lda + k)]) * f16_to_f32(w[size_t(j * s.k + k)]);
          ref += pr;
          mag += std::fabs(pr);
        }
        const double err = std::fabs(c[size_t(i * s.n + j)] - ref);
        worst = std::max(worst, err / mag);
        ASSERT_LE(err, gamma * mag + 1e-6 * std::fabs(ref))
            << "M=" << s.m << " N=" << s.n << " K=" << s.k << " [" << i << "," << j << "]";
      }
  }
  std::printf("fp16-arithmetic GEMM: worst |error| / sum|a*w| = %.3g (bound %.3g)\n", worst, gamma);
}

TEST(GemmNeonFp16, OptInOnly) {
  // Without FFVO_NEON_FP16_GEMM=1, f16 weights go through the f32-FMA kernel at every level.
  if (std::getenv("FFVO_NEON_FP16_GEMM")) GTEST_SKIP() << "FFVO_NEON_FP16_GEMM is set";
  EXPECT_EQ(std::string(gemm_kernel_name(WeightType::F16)).find("fp16acc"), std::string::npos)
      << gemm_kernel_name(WeightType::F16);
}
#endif
