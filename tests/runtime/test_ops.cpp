// Row ops of ops.h at the active ISA level against double-precision formulas and against the
// generic (scalar) row table, on odd and prime shapes with strides.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/gemm.h"
#include "ffvo/runtime/ops.h"
#include "ffvo/runtime/thread_pool.h"
#include "gemm_kernels.h"
#include "vmath_kernels.h"

namespace {

std::vector<float> randn(size_t n, uint32_t seed, float mean = 0.0f, float sd = 1.0f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> d(mean, sd);
  std::vector<float> v(n);
  for (float& x : v) x = d(rng);
  return v;
}

class OpsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ffvo::set_max_isa(ffvo::Isa::Bf16);
    std::printf("[ row kernels: %s ]\n", ffvo::kern::row_kernels().name);
  }
  ffvo::ThreadPool pool{2};
};

const int64_t kWidths[] = {1, 2, 7, 16, 17, 61, 64, 127, 1024, 1031, 4099};

TEST_F(OpsTest, LayerNormMatchesDoubleFormula) {
  for (int64_t n : kWidths) {
    const int64_t m = 5, ld = n + 3;
    // A large common offset checks the two-pass variance (no cancellation).
    auto x = randn(size_t(m * ld), uint32_t(n), 30.0f, 2.0f);
    auto g = randn(size_t(n), 7), b = randn(size_t(n), 8);
    std::vector<float> y(size_t(m * ld), 0.0f);
    ffvo::layer_norm_rows(x.data(), ld, y.data(), ld, m, n, g.data(), b.data(), 1e-6f, &pool);
    for (int64_t r = 0; r < m; ++r) {
      double mean = 0, var = 0;
      for (int64_t j = 0; j < n; ++j) mean += x[size_t(r * ld + j)];
      mean /= double(n);
      for (int64_t j = 0; j < n; ++j) var += std::pow(x[size_t(r * ld + j)] - mean, 2);
      var /= double(n);
      for (int64_t j = 0; j < n; ++j) {
        const double want = (x[size_t(r * ld + j)] - mean) / std::sqrt(var + 1e-6) * g[size_t(j)] + b[size_t(j)];
        ASSERT_NEAR(y[size_t(r * ld + j)], want, 2e-5 * (1 + std::fabs(want))) << "n " << n;
      }
    }
  }
}

TEST_F(OpsTest, LayerNormInPlaceAndNullAffine) {
  const int64_t m = 3, n = 61;
  auto x = randn(size_t(m * n), 3);
  auto y = x;
  ffvo::layer_norm_rows(x.data(), n, x.data(), n, m, n, nullptr, nullptr, 1e-5f);
  ffvo::kern::kRowKernelsGeneric.layer_norm(y.data(), y.data(), n, nullptr, nullptr, 1e-5f);
  for (int64_t j = 0; j < n; ++j) EXPECT_NEAR(x[size_t(j)], y[size_t(j)], 1e-5);
}

TEST_F(OpsTest, HeadLayerNormPerHead) {
  const int heads = 3, hd = 64;
  const int64_t m = 11, ld = 3 * heads * hd;  // q slice of a qkv row
  auto x = randn(size_t(m * ld), 5, 1.0f, 3.0f);
  auto g = randn(size_t(hd), 9), b = randn(size_t(hd), 10);
  auto y = x;
  ffvo::head_layer_norm_inplace(y.data(), ld, m, heads, hd, g.data(), b.data(), 1e-5f, &pool);
  for (int64_t r = 0; r < m; ++r) {
    for (int h = 0; h < heads; ++h) {
      std::vector<float> want(hd);
      ffvo::kern::kRowKernelsGeneric.layer_norm(&x[size_t(r * ld + h * hd)], want.data(), hd,
                                               g.data(), b.data(), 1e-5f);
      for (int c = 0; c < hd; ++c) ASSERT_NEAR(y[size_t(r * ld + h * hd + c)], want[size_t(c)], 1e-5);
    }
    for (int64_t c = heads * hd; c < ld; ++c) ASSERT_EQ(y[size_t(r * ld + c)], x[size_t(r * ld + c)]);
  }
}

// The rule of ops.h written out independently.
void quantize_rule(const float* x, int64_t n, std::vector<uint8_t>* q, float* scale, int32_t* zero) {
  float lo = 0, hi = 0;
  for (int64_t j = 0; j < n; ++j) {
    lo = std::min(lo, x[j]);
    hi = std::max(hi, x[j]);
  }
  float s = (hi - lo) / 255.0f;
  if (s == 0.0f) s = 1.0f;
  const int32_t z = int32_t(std::min(255.0f, std::max(0.0f, std::nearbyint(-lo / s))));
  q->resize(static_cast<size_t>(n));
  for (int64_t j = 0; j < n; ++j) {
    (*q)[size_t(j)] = uint8_t(std::min(255.0f, std::max(0.0f, std::nearbyint(x[j] / s) + float(z))));
  }
  *scale = s;
  *zero = z;
}

TEST_F(OpsTest, QuantizeFollowsTheRule) {
  for (int64_t n : kWidths) {
    const int64_t m = 4;
    auto x = randn(size_t(m * n), uint32_t(100 + n), 0.3f, 1.5f);
    for (int64_t j = 0; j < n; ++j) x[size_t(n + j)] = std::fabs(x[size_t(n + j)]);  // lo = 0
    for (int64_t j = 0; j < n; ++j) x[size_t(2 * n + j)] = 0.0f;                  // all zero
    const int64_t kp = ffvo::quant_k_padded(n), ld = kp + 4;
    std::vector<uint8_t> q(size_t(m * ld), 0xAB);
    std::vector<float> sc(static_cast<size_t>(m));
    std::vector<int32_t> zp(static_cast<size_t>(m));
    ffvo::QuantizedRows out{q.data(), sc.data(), zp.data(), m, n, kp, ld};
    ffvo::quantize_rows_ops(x.data(), n, m, n, &out, &pool);
    for (int64_t r = 0; r < m; ++r) {
      std::vector<uint8_t> want;
      float s;
      int32_t z;
      quantize_rule(&x[size_t(r * n)], n, &want, &s, &z);
      EXPECT_EQ(sc[size_t(r)], s) << "n " << n << " row " << r;
      EXPECT_EQ(zp[size_t(r)], z);
      for (int64_t j = 0; j < n; ++j) ASSERT_EQ(q[size_t(r * ld + j)], want[size_t(j)]) << n << " " << j;
      for (int64_t j = n; j < kp; ++j) ASSERT_EQ(q[size_t(r * ld + j)], uint8_t(z));
      for (int64_t j = kp; j < ld; ++j) ASSERT_EQ(q[size_t(r * ld + j)], 0xAB);  // untouched
    }
    EXPECT_EQ(sc[2], 1.0f);
  }
}

TEST_F(OpsTest, LayerNormQuantizeEqualsQuantizeOfLayerNorm) {
  for (int64_t n : kWidths) {
    const int64_t m = 9, kp = ffvo::quant_k_padded(n);
    auto x = randn(size_t(m * n), uint32_t(200 + n), -1.0f, 2.0f);
    auto g = randn(size_t(n), 1), b = randn(size_t(n), 2);
    std::vector<float> y(size_t(m * n));
    ffvo::layer_norm_rows(x.data(), n, y.data(), n, m, n, g.data(), b.data(), 1e-6f);
    std::vector<uint8_t> q1(size_t(m * kp)), q2(size_t(m * kp));
    std::vector<float> s1(static_cast<size_t>(m)), s2(static_cast<size_t>(m));
    std::vector<int32_t> z1(static_cast<size_t>(m)), z2(static_cast<size_t>(m));
    ffvo::QuantizedRows o1{q1.data(), s1.data(), z1.data(), 0, 0, 0, kp};
    ffvo::QuantizedRows o2{q2.data(), s2.data(), z2.data(), 0, 0, 0, kp};
    ffvo::layer_norm_quantize_rows(x.data(), n, m, n, g.data(), b.data(), 1e-6f, &o1, &pool);
    EXPECT_EQ(o1.m, m);
    EXPECT_EQ(o1.k, n);
    EXPECT_EQ(o1.k_padded, kp);
    // The GEMM's own quantizer (gemm.h) must give the same bytes: one rule for both.
    ffvo::quantize_rows(y.data(), n, m, n, &o2, &pool);
    EXPECT_EQ(q1, q2) << "n " << n;
    EXPECT_EQ(s1, s2);
    EXPECT_EQ(z1, z2);
    std::fill(q2.begin(), q2.end(), 0);
    ffvo::quantize_rows_ops(y.data(), n, m, n, &o2);
    EXPECT_EQ(q1, q2) << "n " << n;
    // Against the generic level: the LayerNorm may differ in the last bit, so q by at most 1.
    std::vector<float> t(static_cast<size_t>(n));
    for (int64_t r = 0; r < m; ++r) {
      std::vector<uint8_t> qg(static_cast<size_t>(kp));
      float sg;
      int32_t zg;
      ffvo::kern::kRowKernelsGeneric.layer_norm_quantize(&x[size_t(r * n)], n, kp, g.data(), b.data(),
                                                        1e-6f, t.data(), qg.data(), &sg, &zg);
      EXPECT_NEAR(s1[size_t(r)], sg, 1e-6 * sg);
      EXPECT_NEAR(z1[size_t(r)], zg, 1);
      for (int64_t j = 0; j < kp; ++j) ASSERT_NEAR(int(q1[size_t(r * kp + j)]), int(qg[size_t(j)]), 1);
    }
  }
}

TEST_F(OpsTest, QuantizeBadOutputThrows) {
  std::vector<float> x(10);
  std::vector<uint8_t> q(12);
  float s;
  int32_t z;
  ffvo::QuantizedRows bad{q.data(), &s, &z, 1, 10, 10, 10};  // ld must be >= 12
  EXPECT_THROW(ffvo::quantize_rows_ops(x.data(), 10, 1, 10, &bad), ffvo::Error);
  ffvo::QuantizedRows no_buf{nullptr, &s, &z, 1, 10, 12, 12};
  EXPECT_THROW(ffvo::layer_norm_quantize_rows(x.data(), 10, 1, 10, nullptr, nullptr, 1e-6f, &no_buf),
               ffvo::Error);
  EXPECT_THROW(ffvo::layer_norm_rows(x.data(), 5, x.data(), 5, 1, 10, nullptr, nullptr, 1e-6f), ffvo::Error);
}

TEST_F(OpsTest, GeluMatchesErf) {
  std::vector<float> x;
  for (float v = -12.0f; v <= 12.0f; v += 0.00731f) x.push_back(v);
  for (float v : {0.0f, -0.0f, 1e-30f, -1e-30f, 0.35355f, -0.35355f, 0.7071068f, -0.7071068f, 30.0f, -30.0f})
    x.push_back(v);
  auto y = x;
  ffvo::gelu(y.data(), int64_t(y.size()), &pool);
  double worst = 0, worst_tail = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double v = x[i];
    const double want = 0.5 * v * std::erfc(-v / std::sqrt(2.0));
    const double err = std::fabs(y[i] - want);
    // relative to |x|: GELU(x) is x times a factor in [0, 1]; erfc tail ~1.2e-7 relative.
    worst = std::max(worst, err / std::max(std::fabs(v), 1e-30));
    ASSERT_LE(err, 3e-7 * std::fabs(v) + 1e-37) << "x = " << v;
    if (v < -1.0 && v > -9.0) {  // negative tail: relative to GELU itself (no cancellation)
      worst_tail = std::max(worst_tail, err / std::fabs(want));
      ASSERT_LE(err, 5e-7 * std::fabs(want)) << "tail x = " << v;
    }
  }
  std::printf("gelu worst error / |x| = %.3g, tail relative %.3g\n", worst, worst_tail);
}

TEST_F(OpsTest, ReluSoftmaxAdds) {
  for (int64_t n : kWidths) {
    const int64_t m = 3, ld = n + 1;
    auto x = randn(size_t(m * ld), uint32_t(300 + n), 0.0f, 4.0f);
    auto r = x;
    ffvo::relu_rows(r.data(), ld, m, n, &pool);
    auto s = x;
    ffvo::softmax_rows(s.data(), ld, m, n, &pool);
    auto g = randn(size_t(n), 4);
    auto a = randn(size_t(m * ld), 5);
    auto y = a;
    ffvo::add_scaled_rows(y.data(), ld, x.data(), ld, m, n, g.data(), &pool);
    auto yb = a;
    ffvo::add_row_bias(yb.data(), ld, m, n, g.data(), &pool);
    for (int64_t i = 0; i < m; ++i) {
      double mx = -1e300, sum = 0;
      for (int64_t j = 0; j < n; ++j) mx = std::max(mx, double(x[size_t(i * ld + j)]));
      for (int64_t j = 0; j < n; ++j) sum += std::exp(x[size_t(i * ld + j)] - mx);
      for (int64_t j = 0; j < n; ++j) {
        const size_t k = size_t(i * ld + j);
        ASSERT_EQ(r[k], x[k] > 0 ? x[k] : 0.0f);
        const double want = std::exp(x[k] - mx) / sum;
        ASSERT_NEAR(s[k], want, 1e-6 * want + 1e-12) << "n " << n;
        // The AVX-512 level may fuse the multiply-add (one rounding instead of two).
        const float xg = x[k] * g[size_t(j)];
        ASSERT_NEAR(y[k], a[k] + xg, 1.2e-7 * (std::fabs(a[k]) + std::fabs(xg)));
        ASSERT_FLOAT_EQ(yb[k], a[k] + g[size_t(j)]);
      }
      ASSERT_EQ(r[size_t(i * ld + n)], x[size_t(i * ld + n)]);  // padding untouched
    }
  }
  std::vector<float> a = {1, 2, 3}, b = {4, 5, 6}, c(3);
  ffvo::add(a.data(), b.data(), c.data(), 3);
  EXPECT_EQ(c, (std::vector<float>{5, 7, 9}));
  ffvo::scale(c.data(), 3, 2.0f);
  EXPECT_EQ(c, (std::vector<float>{10, 14, 18}));
}

TEST_F(OpsTest, RowOpsIndependentOfThreadCount) {
  const int64_t m = 333, n = 1031, kp = ffvo::quant_k_padded(n);
  auto x = randn(size_t(m * n), 77);
  auto g = randn(size_t(n), 78), b = randn(size_t(n), 79);
  std::vector<std::vector<uint8_t>> qs;
  std::vector<std::vector<float>> gs;
  for (int threads : {1, 2, 3}) {
    ffvo::ThreadPool tp(threads);
    std::vector<uint8_t> q(size_t(m * kp));
    std::vector<float> s(static_cast<size_t>(m));
    std::vector<int32_t> z(static_cast<size_t>(m));
    ffvo::QuantizedRows o{q.data(), s.data(), z.data(), m, n, kp, kp};
    ffvo::layer_norm_quantize_rows(x.data(), n, m, n, g.data(), b.data(), 1e-6f, &o, &tp);
    qs.push_back(q);
    auto y = x;
    ffvo::gelu(y.data(), m * n, &tp);
    gs.push_back(y);
  }
  EXPECT_EQ(qs[0], qs[1]);
  EXPECT_EQ(qs[0], qs[2]);
  EXPECT_EQ(gs[0], gs[1]);
  EXPECT_EQ(gs[0], gs[2]);
}

// ---- the active row table against the generic one, kernel by kernel ------------------------
// Odd, prime and sub-vector widths: every level's masked / scalar tails (8 lanes at avx2, 16 at
// avx512) and its unrolled main loops (32 values a step).
const int64_t kTailWidths[] = {1, 2, 3, 5, 7, 8, 9, 13, 15, 31, 32, 33, 61, 127, 1021, 1024, 1031};

TEST_F(OpsTest, ActiveTableIsTheLevelsOwn) {
  const char* name = ffvo::kern::row_kernels().name;
#if defined(__x86_64__)
  const ffvo::Isa isa = ffvo::active_isa();
  if (isa >= ffvo::Isa::Avx512) EXPECT_STREQ(name, "avx512");
  else if (isa >= ffvo::Isa::Avx2) EXPECT_STREQ(name, "avx2");
  else EXPECT_STREQ(name, "generic");
#else
  (void)name;
#endif
}

TEST_F(OpsTest, QuantizeKernelBitIdenticalToGeneric) {
  const ffvo::kern::RowKernels& k = ffvo::kern::row_kernels();
  const ffvo::kern::RowKernels& gen = ffvo::kern::kRowKernelsGeneric;
  for (int64_t n : kTailWidths) {
    const int64_t kp = ffvo::quant_k_padded(n);
    for (int variant = 0; variant < 6; ++variant) {
      std::vector<float> x = randn(size_t(n), uint32_t(400 + 7 * n + variant), 0.2f, 3.0f);
      if (variant == 1) for (float& v : x) v = std::fabs(v);         // lo = 0
      if (variant == 2) for (float& v : x) v = -std::fabs(v) - 1.0f; // hi = 0
      if (variant == 3) for (float& v : x) v = 0.0f;                 // scale 1
      if (variant == 4) {  // s = 1, inv = 1: x * inv lands on .5 ties (half to even)
        for (int64_t j = 0; j < n; ++j) x[size_t(j)] = float(j % 255) + 0.5f;
        x[0] = 255.0f;
      }
      if (variant == 5) x[size_t(n - 1)] = -40.0f;  // the extreme in the tail lanes
      std::vector<uint8_t> q1(size_t(kp) + 3, 0xAB), q2(size_t(kp) + 3, 0xAB);
      float s1 = 0, s2 = 0;
      int32_t z1 = -1, z2 = -1;
      k.quantize(x.data(), n, kp, q1.data(), &s1, &z1);
      gen.quantize(x.data(), n, kp, q2.data(), &s2, &z2);
      ASSERT_EQ(q1, q2) << k.name << " n " << n << " variant " << variant;
      ASSERT_EQ(s1, s2) << n;
      ASSERT_EQ(z1, z2) << n;
    }
  }
}

TEST_F(OpsTest, GemmQuantizeRowsBitIdenticalToGeneric) {
  // quantize_rows (gemm.h) at the active level against quant_rows_generic, rows with a stride.
  for (int64_t n : kTailWidths) {
    const int64_t m = 5, ldx = n + 5, kp = ffvo::quant_k_padded(n), ld = kp + 8;
    auto x = randn(size_t(m * ldx), uint32_t(500 + n), -0.1f, 2.5f);
    for (int64_t j = 0; j < n; ++j) x[size_t(ldx + j)] = 0.0f;
    for (int64_t j = 0; j < n; ++j) x[size_t(2 * ldx + j)] = float(j % 255) + 0.5f;
    x[size_t(2 * ldx)] = 255.0f;
    std::vector<uint8_t> q1(size_t(m * ld), 0xEE), q2(size_t(m * ld), 0xEE);
    std::vector<float> s1(static_cast<size_t>(m)), s2(static_cast<size_t>(m));
    std::vector<int32_t> z1(static_cast<size_t>(m)), z2(static_cast<size_t>(m));
    ffvo::QuantizedRows o1{q1.data(), s1.data(), z1.data(), m, n, kp, ld};
    ffvo::QuantizedRows o2{q2.data(), s2.data(), z2.data(), m, n, kp, ld};
    ffvo::quantize_rows(x.data(), ldx, m, n, &o1, &pool);
    ffvo::gemm_detail::quant_rows_generic(x.data(), ldx, 0, m, n, &o2);
    ASSERT_EQ(q1, q2) << "n " << n;
    ASSERT_EQ(s1, s2) << "n " << n;
    ASSERT_EQ(z1, z2) << "n " << n;
  }
}

TEST_F(OpsTest, LayerNormKernelsMatchGeneric) {
  const ffvo::kern::RowKernels& k = ffvo::kern::row_kernels();
  const ffvo::kern::RowKernels& gen = ffvo::kern::kRowKernelsGeneric;
  for (int64_t n : kTailWidths) {
    const int64_t kp = ffvo::quant_k_padded(n);
    auto x = randn(size_t(n), uint32_t(600 + n), 30.0f, 2.0f);
    auto g = randn(size_t(n), uint32_t(601 + n)), b = randn(size_t(n), uint32_t(602 + n));
    for (int affine = 0; affine < 4; ++affine) {
      const float* gp = (affine & 1) ? g.data() : nullptr;
      const float* bp = (affine & 2) ? b.data() : nullptr;
      // One guard element past the row: the tails must not write it.
      std::vector<float> y1(size_t(n) + 1, 7.0f), y2(size_t(n) + 1, 7.0f);
      k.layer_norm(x.data(), y1.data(), n, gp, bp, 1e-5f);
      gen.layer_norm(x.data(), y2.data(), n, gp, bp, 1e-5f);
      for (int64_t j = 0; j < n; ++j)
        ASSERT_NEAR(y1[size_t(j)], y2[size_t(j)], 2e-5 * (1 + std::fabs(y2[size_t(j)])))
            << k.name << " n " << n << " affine " << affine << " j " << j;
      ASSERT_EQ(y1[size_t(n)], 7.0f) << n;
      // Fused: the LayerNorm written to tmp is the active layer_norm's, bit for bit, and the
      // bytes are the generic quantization of it.
      std::vector<float> t(size_t(n) + 1, 7.0f);
      std::vector<uint8_t> q1(size_t(kp) + 2, 0xAB), q2(size_t(kp) + 2, 0xAB);
      float s1, s2;
      int32_t z1, z2;
      k.layer_norm_quantize(x.data(), n, kp, gp, bp, 1e-5f, t.data(), q1.data(), &s1, &z1);
      for (int64_t j = 0; j < n; ++j) ASSERT_EQ(t[size_t(j)], y1[size_t(j)]) << n << " " << j;
      ASSERT_EQ(t[size_t(n)], 7.0f);
      gen.quantize(y1.data(), n, kp, q2.data(), &s2, &z2);
      ASSERT_EQ(q1, q2) << k.name << " n " << n << " affine " << affine;
      ASSERT_EQ(s1, s2);
      ASSERT_EQ(z1, z2);
    }
    // In place.
    std::vector<float> xi = x, yr(static_cast<size_t>(n));
    k.layer_norm(x.data(), yr.data(), n, g.data(), b.data(), 1e-5f);
    k.layer_norm(xi.data(), xi.data(), n, g.data(), b.data(), 1e-5f);
    ASSERT_EQ(xi, yr) << n;
  }
}

TEST_F(OpsTest, ElementwiseKernelsMatchGeneric) {
  const ffvo::kern::RowKernels& k = ffvo::kern::row_kernels();
  const ffvo::kern::RowKernels& gen = ffvo::kern::kRowKernelsGeneric;
  for (int64_t n : kTailWidths) {
    auto x = randn(size_t(n) + 1, uint32_t(700 + n), 0.0f, 4.0f);
    auto a = randn(size_t(n) + 1, uint32_t(701 + n)), g = randn(size_t(n), uint32_t(702 + n));
    x[size_t(n)] = a[size_t(n)] = 7.0f;  // guard past the row
    auto r1 = x, r2 = x;
    k.relu(r1.data(), n);
    gen.relu(r2.data(), n);
    ASSERT_EQ(r1, r2) << k.name << " relu n " << n;
    auto e1 = x, e2 = x;
    k.gelu(e1.data(), n);
    gen.gelu(e2.data(), n);
    for (int64_t j = 0; j < n; ++j)
      ASSERT_NEAR(e1[size_t(j)], e2[size_t(j)], 3e-7 * std::fabs(x[size_t(j)]) + 1e-37) << "gelu n " << n;
    ASSERT_EQ(e1[size_t(n)], 7.0f);
    auto m1 = x, m2 = x;
    k.softmax(m1.data(), n);
    gen.softmax(m2.data(), n);
    for (int64_t j = 0; j < n; ++j)
      ASSERT_NEAR(m1[size_t(j)], m2[size_t(j)], 1.5e-6 * m2[size_t(j)] + 1e-12) << "softmax n " << n;
    ASSERT_EQ(m1[size_t(n)], 7.0f);
    for (const float* gp : {static_cast<const float*>(nullptr), static_cast<const float*>(g.data())}) {
      auto y1 = a, y2 = a;
      k.add_scaled(y1.data(), x.data(), n, gp);
      gen.add_scaled(y2.data(), x.data(), n, gp);
      for (int64_t j = 0; j < n; ++j) {
        const float xg = gp ? x[size_t(j)] * gp[j] : x[size_t(j)];
        ASSERT_NEAR(y1[size_t(j)], y2[size_t(j)], 1.2e-7 * (std::fabs(a[size_t(j)]) + std::fabs(xg)))
            << "add_scaled n " << n;
      }
      ASSERT_EQ(y1[size_t(n)], 7.0f);
    }
    std::vector<float> s1(size_t(n) + 1, 7.0f), s2(size_t(n) + 1, 7.0f);
    k.add(a.data(), x.data(), s1.data(), n);
    gen.add(a.data(), x.data(), s2.data(), n);
    ASSERT_EQ(s1, s2) << "add n " << n;
  }
}

}  // namespace
