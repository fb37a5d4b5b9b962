// Packed linear layers at the ISA level active in this process (ctest runs the binary at each
// level): every weight type against a scalar double-precision reference on odd and prime
// shapes, the int8 accumulators bit-exact, epilogues, zero-copy views, thread-count
// independence, and int8 inputs that would saturate an int16 pair sum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <vector>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/gemm.h"
#include "ffvo/runtime/half.h"
#include "gemm_kernels.h"

using namespace ffvo;

namespace {

struct Shape { int64_t m, n, k; };

// M below the 6-row micro-tile, N off the 64-column panel, K = 588 (patch embed), K % 4 != 0,
// K = 1, M = 1, primes, and one taller M.
const Shape kShapes[] = {{1, 1, 1},    {1, 64, 588},  {5, 67, 588},  {7, 130, 1},
                         {13, 61, 127}, {6, 64, 4},    {37, 200, 333}, {3, 129, 2},
                         {23, 257, 97}, {131, 70, 64}, {2, 5, 6}};

struct Layer {
  WeightType type;
  int64_t n, k;
  std::vector<float> w_eff;      // the weights as the kernel sees them, [n][k]
  std::vector<float> w_f32;      // F32 source
  std::vector<uint16_t> w_16;    // F16 / BF16 source
  std::vector<int8_t> w_s8;      // S8 source
  std::vector<float> scale, bias;
  PackedLinear packed;
};

Layer make_layer(WeightType t, int64_t n, int64_t k, bool with_bias, uint32_t seed,
                 ThreadPool* pool = nullptr) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Layer L;
  L.type = t;
  L.n = n;
  L.k = k;
  L.w_eff.resize(size_t(n * k));
  if (with_bias) {
    L.bias.resize(size_t(n));
    for (auto& b : L.bias) b = u(rng);
  }
  const float* bias = with_bias ? L.bias.data() : nullptr;
  const void* src = nullptr;
  switch (t) {
    case WeightType::F32:
      L.w_f32.resize(L.w_eff.size());
      for (size_t i = 0; i < L.w_f32.size(); ++i) L.w_eff[i] = L.w_f32[i] = u(rng);
      src = L.w_f32.data();
      break;
    case WeightType::F16:
    case WeightType::BF16:
      L.w_16.resize(L.w_eff.size());
      for (size_t i = 0; i < L.w_16.size(); ++i) {
        const float v = u(rng);
        L.w_16[i] = t == WeightType::F16 ? f32_to_f16(v) : f32_to_bf16(v);
        L.w_eff[i] = t == WeightType::F16 ? f16_to_f32(L.w_16[i]) : bf16_to_f32(L.w_16[i]);
      }
      src = L.w_16.data();
      break;
    case WeightType::S8:
      L.w_s8.resize(L.w_eff.size());
      L.scale.resize(size_t(n));
      for (auto& s : L.scale) s = 0.002f + 0.01f * (u(rng) + 1.0f);
      for (size_t i = 0; i < L.w_s8.size(); ++i) {
        L.w_s8[i] = int8_t(int(rng() % 256) - 128);
        L.w_eff[i] = float(L.w_s8[i]);  // the scale is applied in the reference
      }
      src = L.w_s8.data();
      break;
  }
  L.packed = pack_linear(t, src, n, k, t == WeightType::S8 ? L.scale.data() : nullptr, bias, pool);
  return L;
}

std::vector<float> random_acts(int64_t m, int64_t ld, uint32_t seed, float lo = -2.0f, float hi = 2.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> a(size_t(m * ld));
  for (auto& v : a) v = u(rng);
  return a;
}

// Scalar quantization (the generic kernel), the reference for every level.
struct RowsBuf {
  std::vector<uint8_t> q;
  std::vector<float> scale;
  std::vector<int32_t> zero;
  QuantizedRows rows;
  RowsBuf(int64_t m, int64_t k, int64_t extra_ld = 0) {
    rows.ld = quant_k_padded(k) + extra_ld;
    q.assign(size_t(m * rows.ld), 0xee);
    scale.resize(size_t(m));
    zero.resize(size_t(m));
    rows.q = q.data();
    rows.scale = scale.data();
    rows.zero = zero.data();
    rows.m = m;
    rows.k = k;
    rows.k_padded = quant_k_padded(k);
  }
};

// Reference outputs in double, plus Σ|a·w| per element for the tolerance.
struct Ref {
  std::vector<double> y, abs_sum;
};

Ref reference(const Layer& L, const float* a, int64_t lda, int64_t m, const Epilogue& ep) {
  Ref r;
  r.y.resize(size_t(m * L.n));
  r.abs_sum.resize(r.y.size());
  const bool bf16_acts = L.type == WeightType::BF16 &&
                         std::string(gemm_kernel_name(WeightType::BF16)).find("avx512bf16") != std::string::npos;
  RowsBuf qb(m, L.k);
  if (L.type == WeightType::S8) gemm_detail::quant_rows_generic(a, lda, 0, m, L.k, &qb.rows);
  for (int64_t i = 0; i < m; ++i) {
    for (int64_t j = 0; j < L.n; ++j) {
      double s = 0, sa = 0;
      if (L.type == WeightType::S8) {
        int64_t acc = 0;
        for (int64_t k = 0; k < L.k; ++k)
          acc += int64_t(int(qb.q[size_t(i * qb.rows.ld + k)]) - qb.zero[size_t(i)]) * L.w_s8[size_t(j * L.k + k)];
        s = double(acc) * double(float(qb.scale[size_t(i)] * L.scale[size_t(j)]));
        sa = std::fabs(s);
      } else {
        for (int64_t k = 0; k < L.k; ++k) {
          float av = a[i * lda + k];
          if (bf16_acts) av = bf16_to_f32(f32_to_bf16(av));
          const double p = double(av) * L.w_eff[size_t(j * L.k + k)];
          s += p;
          sa += std::fabs(p);
        }
      }
      double v = s + (L.bias.empty() ? 0.0 : L.bias[size_t(j)]);
      sa += L.bias.empty() ? 0.0 : std::fabs(L.bias[size_t(j)]);
      if (ep.act == Activation::Gelu) v = 0.5 * v * (1.0 + std::erf(v / std::sqrt(2.0)));
      else if (ep.act == Activation::Relu) v = v > 0 ? v : 0;
      if (ep.residual) {
        const double g = ep.gamma ? ep.gamma[j] : 1.0;
        v = ep.residual[i * ep.ld_residual + j] + g * v;
        sa = sa * std::fabs(g) + std::fabs(ep.residual[i * ep.ld_residual + j]);
      }
      r.y[size_t(i * L.n + j)] = v;
      r.abs_sum[size_t(i * L.n + j)] = sa;
    }
  }
  return r;
}

// XNNPACK-style tolerance: c·eps·Σ|a·w| (plus a relative term for the epilogue's own
// rounding and the vector GELU's approximation).
void expect_close(const Ref& r, const float* c, int64_t ldc, int64_t m, int64_t n, const char* what,
                  double c_eps = 8.0) {
  const double eps = std::ldexp(1.0, -24);
  int bad = 0;
  for (int64_t i = 0; i < m && bad < 5; ++i)
    for (int64_t j = 0; j < n && bad < 5; ++j) {
      const double ref = r.y[size_t(i * n + j)];
      const double tol = c_eps * eps * r.abs_sum[size_t(i * n + j)] + 2e-6 * std::fabs(ref) + 1e-30;
      const double got = c[i * ldc + j];
      if (!(std::fabs(got - ref) <= tol)) {
        ADD_FAILURE() << what << ": [" << i << "," << j << "] got " << got << " want " << ref
                      << " tol " << tol << " (M=" << m << " N=" << n << ")";
        ++bad;
      }
    }
}

const WeightType kTypes[] = {WeightType::F32, WeightType::F16, WeightType::BF16, WeightType::S8};

}  // namespace

TEST(Gemm, ReportsLevelAndKernels) {
  std::printf("gemm at isa %s:", isa_name(active_isa()));
  for (WeightType t : kTypes) std::printf(" %s=%s", weight_type_name(t), gemm_kernel_name(t));
  std::printf("\n");
  const std::string s8 = gemm_kernel_name(WeightType::S8);
  if (active_isa() >= Isa::Vnni) {
    EXPECT_TRUE(s8.find("vnni") != std::string::npos || s8.find("amx") != std::string::npos) << s8;
  }
  if (active_isa() >= Isa::Bf16) {
    set_bf16_path(Bf16Path::Dot);
    EXPECT_NE(std::string(gemm_kernel_name(WeightType::BF16)).find("avx512bf16"), std::string::npos);
    set_bf16_path(Bf16Path::Widen);
    EXPECT_EQ(std::string(gemm_kernel_name(WeightType::BF16)).find("avx512bf16"), std::string::npos);
    set_bf16_path(Bf16Path::Auto);
  }
  if (active_isa() == Isa::Generic) {
    EXPECT_NE(s8.find("generic"), std::string::npos);
  }
}

// At the Bf16 level both BF16 paths run (dot and widen); elsewhere the one path twice.
const Bf16Path kBf16Paths[] = {Bf16Path::Dot, Bf16Path::Widen};

struct Bf16PathScope {
  explicit Bf16PathScope(Bf16Path p) { set_bf16_path(p); }
  ~Bf16PathScope() { set_bf16_path(Bf16Path::Auto); }
};

TEST(Gemm, EveryTypeMatchesReferenceOnOddShapes) {
  uint32_t seed = 1;
  for (WeightType t : kTypes)
  for (Bf16Path path : kBf16Paths) {
    if (t != WeightType::BF16 && path == Bf16Path::Widen) continue;
    Bf16PathScope scope(path);
    for (const Shape& s : kShapes) {
      const Layer L = make_layer(t, s.n, s.k, /*with_bias=*/(seed & 1) != 0, seed);
      const int64_t lda = s.k + 3, ldc = s.n + 5;
      const auto a = random_acts(s.m, lda, seed + 100);
      std::vector<float> c(size_t(s.m * ldc), -7.0f);
      linear(a.data(), lda, s.m, L.packed, c.data(), ldc, Epilogue{}, nullptr);
      char what[96];
      std::snprintf(what, sizeof what, "%s %s M=%lld N=%lld K=%lld", weight_type_name(t),
                    gemm_kernel_name(t), (long long)s.m, (long long)s.n, (long long)s.k);
      expect_close(reference(L, a.data(), lda, s.m, Epilogue{}), c.data(), ldc, s.m, s.n, what);
      // Columns past N (inside ldc) are left alone.
      for (int64_t i = 0; i < s.m; ++i)
        for (int64_t j = s.n; j < ldc; ++j) ASSERT_EQ(c[size_t(i * ldc + j)], -7.0f) << what;
      ++seed;
    }
  }
}

TEST(Gemm, Int8AccumulatorsBitExact) {
  uint32_t seed = 77;
  for (const Shape& s : kShapes) {
    const Layer L = make_layer(WeightType::S8, s.n, s.k, false, seed);
    const auto a = random_acts(s.m, s.k, seed + 1, -1.5f, 3.0f);
    RowsBuf qb(s.m, s.k, 8);
    quantize_rows(a.data(), s.k, s.m, s.k, &qb.rows, nullptr);
    const int64_t ld = s.n + 3;
    std::vector<int32_t> acc(size_t(s.m * ld), 0x5a5a5a5a);
    linear_q_s32(qb.rows, L.packed, acc.data(), ld, nullptr);
    for (int64_t i = 0; i < s.m; ++i)
      for (int64_t j = 0; j < s.n; ++j) {
        int64_t want = 0;
        for (int64_t k = 0; k < s.k; ++k)
          want += int64_t(int(qb.q[size_t(i * qb.rows.ld + k)]) - qb.zero[size_t(i)]) * L.w_s8[size_t(j * s.k + k)];
        ASSERT_EQ(acc[size_t(i * ld + j)], want) << gemm_kernel_name(WeightType::S8) << " M=" << s.m
                                                 << " N=" << s.n << " K=" << s.k << " at " << i << "," << j;
      }
    ++seed;
  }
}

TEST(Gemm, Int8SaturationProneInputsStayExact) {
  // q = 255 everywhere with zero point 0, against all-127 and all -128 weights: a vpmaddubsw
  // pair sum would be 2·255·127 = 64770 or -65280, far outside int16.
  const int64_t m = 7, n = 70, k = 1027;
  for (int wv : {127, -128}) {
    std::vector<int8_t> w(size_t(n * k), int8_t(wv));
    std::vector<float> scale(size_t(n), 1.0f);
    const PackedLinear P = pack_linear(WeightType::S8, w.data(), n, k, scale.data(), nullptr, nullptr);
    RowsBuf qb(m, k);
    std::fill(qb.q.begin(), qb.q.end(), uint8_t(255));
    std::fill(qb.zero.begin(), qb.zero.end(), 0);
    std::fill(qb.scale.begin(), qb.scale.end(), 1.0f);
    std::vector<int32_t> acc(size_t(m * n));
    linear_q_s32(qb.rows, P, acc.data(), n, nullptr);
    // k_padded = 1028: the padding byte is 255 too here (not the zero point), but its weight
    // is 0, so it must contribute nothing.
    for (int32_t v : acc) ASSERT_EQ(v, int32_t(255 * wv * k)) << gemm_kernel_name(WeightType::S8);
    std::vector<float> c(size_t(m * n));
    linear_q(qb.rows, P, c.data(), n, Epilogue{}, nullptr);
    for (float v : c) ASSERT_EQ(v, float(255 * wv * k));
  }
}

// The narrowing rule of gemm.h (narrow_s8_weights), written out independently: columns whose
// max |q| exceeds 64 become rint(q / 2) (half to even) with twice the scale.
Layer narrowed_reference(const Layer& L) {
  Layer N;
  N.type = L.type;
  N.n = L.n;
  N.k = L.k;
  N.w_s8 = L.w_s8;
  N.w_eff = L.w_eff;
  N.scale = L.scale;
  N.bias = L.bias;
  for (int64_t j = 0; j < L.n; ++j) {
    int maxabs = 0;
    for (int64_t k = 0; k < L.k; ++k) maxabs = std::max(maxabs, std::abs(int(L.w_s8[size_t(j * L.k + k)])));
    if (maxabs <= 64) continue;
    N.scale[size_t(j)] = L.scale[size_t(j)] * 2.0f;
    for (int64_t k = 0; k < L.k; ++k) {
      const size_t i = size_t(j * L.k + k);
      N.w_s8[i] = int8_t(std::nearbyint(double(L.w_s8[i]) / 2.0));  // FE_TONEAREST: half to even
      N.w_eff[i] = float(N.w_s8[i]);
    }
  }
  N.packed = narrow_s8_weights(L.packed, nullptr);
  return N;
}

TEST(Gemm, Int8NarrowWeightsExactAndAsDocumented) {
  uint32_t seed = 301;
  for (const Shape& s : kShapes) {
    const Layer L = make_layer(WeightType::S8, s.n, s.k, (seed & 1) != 0, seed);
    const Layer N = narrowed_reference(L);
    ASSERT_TRUE(N.packed.s8_narrow());
    const std::string kname = gemm_kernel_name(N.packed);
    if (active_isa() == Isa::Avx2) {
      EXPECT_NE(kname.find("maddubs"), std::string::npos) << kname;
      if (!L.packed.s8_narrow()) {
        EXPECT_EQ(std::string(gemm_kernel_name(L.packed)).find("maddubs"), std::string::npos);
      }
    }
    // int32 sums bit-exact against the narrowed weights.
    const auto a = random_acts(s.m, s.k, seed + 1, -1.5f, 3.0f);
    RowsBuf qb(s.m, s.k, 8);
    quantize_rows(a.data(), s.k, s.m, s.k, &qb.rows, nullptr);
    const int64_t ld = s.n + 3;
    std::vector<int32_t> acc(size_t(s.m * ld), 0x5a5a5a5a);
    linear_q_s32(qb.rows, N.packed, acc.data(), ld, nullptr);
    for (int64_t i = 0; i < s.m; ++i)
      for (int64_t j = 0; j < s.n; ++j) {
        int64_t want = 0;
        for (int64_t k = 0; k < s.k; ++k)
          want += int64_t(int(qb.q[size_t(i * qb.rows.ld + k)]) - qb.zero[size_t(i)]) * N.w_s8[size_t(j * s.k + k)];
        ASSERT_EQ(acc[size_t(i * ld + j)], want) << kname << " M=" << s.m << " N=" << s.n
                                                 << " K=" << s.k << " at " << i << "," << j;
      }
    // Float outputs with scales and bias through the epilogue.
    const int64_t ldc = s.n + 5;
    std::vector<float> c(size_t(s.m * ldc), -7.0f);
    linear(a.data(), s.k, s.m, N.packed, c.data(), ldc, Epilogue{}, nullptr);
    expect_close(reference(N, a.data(), s.k, s.m, Epilogue{}), c.data(), ldc, s.m, s.n, kname.c_str());
    for (int64_t i = 0; i < s.m; ++i)
      for (int64_t j = s.n; j < ldc; ++j) ASSERT_EQ(c[size_t(i * ldc + j)], -7.0f) << kname;
    ++seed;
  }
}

TEST(Gemm, Int8NarrowDetectionAndSaturationBound) {
  const int64_t m = 7, n = 70, k = 1027;
  std::vector<float> scale(size_t(n), 1.0f);
  // Every |w| <= 64 is narrow; one 65 anywhere is not.
  std::vector<int8_t> w(size_t(n * k), int8_t(64));
  EXPECT_TRUE(pack_linear(WeightType::S8, w.data(), n, k, scale.data(), nullptr, nullptr).s8_narrow());
  w[size_t(69 * k + 1026)] = 65;
  EXPECT_FALSE(pack_linear(WeightType::S8, w.data(), n, k, scale.data(), nullptr, nullptr).s8_narrow());
  EXPECT_FALSE(pack_linear(WeightType::F32, std::vector<float>(size_t(n * k), 1.0f).data(), n, k,
                           nullptr, nullptr, nullptr).s8_narrow());
  EXPECT_THROW(narrow_s8_weights(PackedLinear(), nullptr), Error);
  // The largest pair sums narrow weights allow: q = 255 against ±64, 2·255·64 = 32640.
  for (int wv : {64, -64}) {
    std::vector<int8_t> wn(size_t(n * k), int8_t(wv));
    const PackedLinear P = pack_linear(WeightType::S8, wn.data(), n, k, scale.data(), nullptr, nullptr);
    ASSERT_TRUE(P.s8_narrow());
    RowsBuf qb(m, k);
    std::fill(qb.q.begin(), qb.q.end(), uint8_t(255));
    std::fill(qb.zero.begin(), qb.zero.end(), 0);
    std::fill(qb.scale.begin(), qb.scale.end(), 1.0f);
    std::vector<int32_t> acc(size_t(m * n));
    linear_q_s32(qb.rows, P, acc.data(), n, nullptr);
    for (int32_t v : acc) ASSERT_EQ(v, int32_t(255 * wv * k)) << gemm_kernel_name(P);
  }
}

TEST(Gemm, QuantizeRowsMatchesScalarBytes) {
  for (int64_t k : {1, 3, 16, 17, 588, 1024}) {
    const int64_t m = 9;
    auto x = random_acts(m, k, uint32_t(k), -0.17f, 4.0f);
    for (int64_t i = 0; i < k; ++i) x[size_t(2 * k + i)] = 0.0f;       // an all-zero row
    for (int64_t i = 0; i < k; ++i) x[size_t(3 * k + i)] = 1.0f + i;    // all positive
    for (int64_t i = 0; i < k; ++i) x[size_t(4 * k + i)] = -0.5f - i;   // all negative
    RowsBuf got(m, k), want(m, k);
    quantize_rows(x.data(), k, m, k, &got.rows, nullptr);
    gemm_detail::quant_rows_generic(x.data(), k, 0, m, k, &want.rows);
    EXPECT_EQ(got.q, want.q) << "k=" << k;
    EXPECT_EQ(got.zero, want.zero);
    EXPECT_EQ(got.scale, want.scale);
    for (int64_t i = 0; i < m; ++i) {
      for (int64_t j = 0; j < k; ++j) {
        const float deq = got.scale[size_t(i)] * float(int(got.q[size_t(i * got.rows.ld + j)]) - got.zero[size_t(i)]);
        ASSERT_NEAR(deq, x[size_t(i * k + j)], 0.5001f * got.scale[size_t(i)] + 1e-6f);
      }
      for (int64_t j = k; j < got.rows.k_padded; ++j)
        ASSERT_EQ(int(got.q[size_t(i * got.rows.ld + j)]), got.zero[size_t(i)]);
    }
  }
}

TEST(Gemm, EpilogueBiasGeluLayerScaleResidualBf16) {
  const int64_t m = 11, n = 131, k = 75;
  for (WeightType t : kTypes)
  for (Bf16Path path : kBf16Paths) {
    if (t != WeightType::BF16 && path == Bf16Path::Widen) continue;
    Bf16PathScope scope(path);
    const Layer L = make_layer(t, n, k, true, 900 + int(t));
    const auto a = random_acts(m, k, 901);
    std::vector<float> layer_scale(static_cast<size_t>(n));
    for (int64_t j = 0; j < n; ++j) layer_scale[size_t(j)] = 0.1f + 0.01f * float(j % 17);
    for (Activation act : {Activation::None, Activation::Gelu, Activation::Relu}) {
      // In-place residual: C holds the residual stream and is updated.
      std::vector<float> c = random_acts(m, n, 902);
      const std::vector<float> residual = c;
      std::vector<uint16_t> out16(size_t(m * n));
      Epilogue ep;
      ep.act = act;
      ep.gamma = layer_scale.data();
      ep.residual = c.data();
      ep.ld_residual = n;
      ep.bf16_out = out16.data();
      ep.ld_bf16 = n;
      Epilogue ref_ep = ep;
      ref_ep.residual = residual.data();
      const Ref r = reference(L, a.data(), k, m, ref_ep);
      linear(a.data(), k, m, L.packed, c.data(), n, ep, nullptr);
      std::string what = std::string(weight_type_name(t)) + " act " + std::to_string(int(act));
      expect_close(r, c.data(), n, m, n, what.c_str());
      for (size_t i = 0; i < c.size(); ++i) ASSERT_EQ(out16[i], f32_to_bf16(c[i])) << what << " at " << i;
      // bf16 only, no f32 output.
      std::vector<uint16_t> only16(size_t(m * n));
      Epilogue ep2;
      ep2.act = act;
      ep2.bf16_out = only16.data();
      ep2.ld_bf16 = n;
      std::vector<float> c2(size_t(m * n));
      linear(a.data(), k, m, L.packed, c2.data(), n, Epilogue{ep2.act}, nullptr);
      linear(a.data(), k, m, L.packed, nullptr, 0, ep2, nullptr);
      for (size_t i = 0; i < c2.size(); ++i) ASSERT_EQ(only16[i], f32_to_bf16(c2[i])) << what;
    }
  }
}

TEST(Gemm, ResultsBitwiseIndependentOfThreadCount) {
  ThreadPool p2(2), p3(3);
  for (WeightType t : kTypes)
  for (Bf16Path path : kBf16Paths) {
    if (t != WeightType::BF16 && path == Bf16Path::Widen) continue;
    Bf16PathScope scope(path);
    for (const Shape& s : {Shape{97, 300, 130}, Shape{5, 67, 588}, Shape{200, 64, 33}}) {
      const Layer L = make_layer(t, s.n, s.k, true, 31);
      const auto a = random_acts(s.m, s.k, 32);
      Epilogue ep;
      ep.act = Activation::Gelu;
      std::vector<float> c1(size_t(s.m * s.n)), c2(c1.size()), c3(c1.size());
      linear(a.data(), s.k, s.m, L.packed, c1.data(), s.n, ep, nullptr);
      linear(a.data(), s.k, s.m, L.packed, c2.data(), s.n, ep, &p2);
      linear(a.data(), s.k, s.m, L.packed, c3.data(), s.n, ep, &p3);
      EXPECT_EQ(0, std::memcmp(c1.data(), c2.data(), c1.size() * 4)) << weight_type_name(t);
      EXPECT_EQ(0, std::memcmp(c1.data(), c3.data(), c1.size() * 4)) << weight_type_name(t);
      // Packing with a pool gives the same bytes.
      const Layer L3 = make_layer(t, s.n, s.k, true, 31, &p3);
      ASSERT_EQ(L.packed.bytes(), L3.packed.bytes());
      EXPECT_EQ(0, std::memcmp(L.packed.data(), L3.packed.data(), L.packed.bytes()));
    }
  }
}

TEST(Gemm, ZeroCopyViewOfPackedBytes) {
  const int64_t m = 9, n = 100, k = 45;
  for (WeightType t : kTypes) {
    const Layer L = make_layer(t, n, k, true, 55);
    const size_t bytes = packed_linear_bytes(t, n, k);
    ASSERT_EQ(bytes, L.packed.bytes());
    void* buf = std::aligned_alloc(64, bytes + 64);
    const void* src = t == WeightType::F32 ? static_cast<const void*>(L.w_f32.data())
                      : t == WeightType::S8 ? static_cast<const void*>(L.w_s8.data())
                                            : static_cast<const void*>(L.w_16.data());
    pack_linear_into(buf, bytes, t, src, n, k, L.scale.empty() ? nullptr : L.scale.data(),
                     L.bias.data(), nullptr);
    const std::string tag = packed_layout_tag(t);
    const PackedLinear V = view_packed_linear(t, n, k, buf, bytes, tag, "test blob");
    EXPECT_FALSE(V.owns_data());
    EXPECT_EQ(V.data(), buf);
    const auto a = random_acts(m, k, 56);
    std::vector<float> c1(size_t(m * n)), c2(c1.size());
    linear(a.data(), k, m, L.packed, c1.data(), n, Epilogue{}, nullptr);
    linear(a.data(), k, m, V, c2.data(), n, Epilogue{}, nullptr);
    EXPECT_EQ(0, std::memcmp(c1.data(), c2.data(), c1.size() * 4)) << weight_type_name(t);
    EXPECT_THROW(view_packed_linear(t, n, k, buf, bytes, "PACK_OTHER_V9", "test blob"), Error);
    EXPECT_THROW(view_packed_linear(t, n, k, buf, bytes - 64, tag, "test blob"), Error);
    EXPECT_THROW(view_packed_linear(t, n, k, static_cast<uint8_t*>(buf) + 4, bytes, tag, "test blob"), Error);
    EXPECT_THROW(pack_linear_into(buf, bytes - 1, t, src, n, k, L.scale.data(), nullptr, nullptr), Error);
    std::free(buf);
  }
  EXPECT_STREQ(packed_layout_tag(WeightType::S8), "PACK_S8_NR64_K4_V1");
}

TEST(Gemm, BadArgumentsThrow) {
  std::vector<float> w(12, 1.0f), a(12, 1.0f), c(12);
  EXPECT_THROW(pack_linear(WeightType::F32, w.data(), 0, 4, nullptr, nullptr, nullptr), Error);
  EXPECT_THROW(pack_linear(WeightType::F32, nullptr, 3, 4, nullptr, nullptr, nullptr), Error);
  std::vector<int8_t> w8(12, 1);
  EXPECT_THROW(pack_linear(WeightType::S8, w8.data(), 3, 4, nullptr, nullptr, nullptr), Error);
  EXPECT_THROW(packed_linear_bytes(WeightType::S8, 1, 70000), Error);
  const PackedLinear P = pack_linear(WeightType::F32, w.data(), 3, 4, nullptr, nullptr, nullptr);
  EXPECT_THROW(linear(a.data(), 3, 1, P, c.data(), 3, Epilogue{}, nullptr), Error);   // lda < K
  EXPECT_THROW(linear(a.data(), 4, 1, P, c.data(), 2, Epilogue{}, nullptr), Error);   // ldc < N
  EXPECT_THROW(linear(a.data(), 4, 1, P, nullptr, 0, Epilogue{}, nullptr), Error);    // no output
  EXPECT_THROW(linear(a.data(), 4, 1, PackedLinear{}, c.data(), 3, Epilogue{}, nullptr), Error);
  RowsBuf qb(1, 4);
  EXPECT_THROW(linear_q(qb.rows, P, c.data(), 3, Epilogue{}, nullptr), Error);        // not s8
  linear(a.data(), 4, 0, P, c.data(), 3, Epilogue{}, nullptr);                        // M = 0: no-op
}

// Counting allocations of this thread only while a test asks for it (the replacement below is
// inert otherwise, so the other suites in this binary are unaffected).
namespace {
thread_local bool g_count_allocs = false;
thread_local int64_t g_allocs = 0;
}  // namespace

// GCC pairs these replacements with the call sites and warns about malloc/free; they are a
// matched pair by construction.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(size_t n) {
  if (g_count_allocs) ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

TEST(Gemm, NoHeapAllocationAfterWarmUp) {
  const int64_t m = 50, n = 70, k = 90;
  ThreadPool pool(2);
  for (WeightType t : kTypes) {
    const Layer L = make_layer(t, n, k, true, 5);
    const auto a = random_acts(m, k, 6);
    std::vector<float> c(size_t(m * n));
    Epilogue ep;
    ep.act = Activation::Gelu;
    linear(a.data(), k, m, L.packed, c.data(), n, ep, &pool);  // warm-up: scratch grows here
    g_count_allocs = true;
    g_allocs = 0;
    for (int r = 0; r < 3; ++r) linear(a.data(), k, m, L.packed, c.data(), n, ep, &pool);
    linear(a.data(), k, m / 2, L.packed, c.data(), n, ep, &pool);  // smaller shapes reuse it too
    g_count_allocs = false;
    EXPECT_EQ(g_allocs, 0) << weight_type_name(t);
  }
}

// AMX must give the VNNI kernel's int32 sums and therefore bitwise the same outputs, including
// K tails (< 64 k), partial 32-row blocks and all epilogues; skipped without AMX.
TEST(Gemm, Int8AmxMatchesVnniBitwise) {
  const char* env = std::getenv("FFVO_AMX");
  const bool amx_default = !(env && *env == '0');  // restored at the end for the other tests
  if (!set_amx_enabled(true)) {
    set_amx_enabled(amx_default);
    GTEST_SKIP() << "AMX not used at isa " << isa_name(active_isa());
  }
  const std::string amx_name = gemm_kernel_name(WeightType::S8);
  set_amx_enabled(false);
  EXPECT_NE(amx_name.find("amx"), std::string::npos);
  ThreadPool pool(3);
  const Shape shapes[] = {{64, 130, 1024}, {100, 64, 70}, {33, 67, 588}, {32, 64, 64},
                          {31, 64, 128},  {97, 300, 130}, {200, 129, 1027}, {5, 70, 256}};
  uint32_t seed = 400;
  for (const Shape& s : shapes) {
    const Layer L = make_layer(WeightType::S8, s.n, s.k, true, seed);
    const auto a = random_acts(s.m, s.k, seed + 1);
    RowsBuf qb(s.m, s.k);
    quantize_rows(a.data(), s.k, s.m, s.k, &qb.rows, nullptr);
    std::vector<int32_t> acc_v(size_t(s.m * s.n)), acc_a(acc_v.size());
    std::vector<float> c_v(acc_v.size()), c_a(acc_v.size());
    Epilogue ep;
    ep.act = Activation::Gelu;
    linear_q_s32(qb.rows, L.packed, acc_v.data(), s.n, &pool);
    linear_q(qb.rows, L.packed, c_v.data(), s.n, ep, &pool);
    set_amx_enabled(true);
    linear_q_s32(qb.rows, L.packed, acc_a.data(), s.n, &pool);
    linear_q(qb.rows, L.packed, c_a.data(), s.n, ep, nullptr);
    set_amx_enabled(false);
    for (int64_t i = 0; i < s.m; ++i)
      for (int64_t j = 0; j < s.n; ++j) {
        int64_t want = 0;
        for (int64_t k = 0; k < s.k; ++k)
          want += int64_t(int(qb.q[size_t(i * qb.rows.ld + k)]) - qb.zero[size_t(i)]) * L.w_s8[size_t(j * s.k + k)];
        ASSERT_EQ(acc_a[size_t(i * s.n + j)], want) << amx_name << " M=" << s.m << " N=" << s.n
                                                    << " K=" << s.k << " at " << i << "," << j;
      }
    EXPECT_EQ(acc_v, acc_a);
    EXPECT_EQ(0, std::memcmp(c_v.data(), c_a.data(), c_v.size() * 4)) << "M=" << s.m << " K=" << s.k;
    ++seed;
  }
  set_amx_enabled(amx_default);
}
