// Per-channel int8 weight quantization and the f16 / bf16 array conversions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ffvo/quant/formats.h"
#include "ffvo/quant/int8.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/half.h"

using namespace ffvo;
using namespace ffvo::quant;

namespace {
std::vector<float> random_weights(int64_t rows, int64_t cols, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> nd(0.0f, 0.02f);
  std::vector<float> w(size_t(rows * cols));
  for (int64_t r = 0; r < rows; ++r) {
    float row_gain = std::exp(float(r % 5) - 2.0f);  // rows of very different magnitudes
    for (int64_t j = 0; j < cols; ++j) w[size_t(r * cols + j)] = nd(rng) * row_gain;
  }
  return w;
}
}  // namespace

TEST(Int8, ScaleIsRowMaxOver127AndRangeIsSymmetric) {
  const int64_t rows = 37, cols = 61;
  auto w = random_weights(rows, cols, 3);
  Int8Weights q = quantize_per_channel_s8("blk.fc1.weight", w.data(), rows, cols);
  ASSERT_EQ(q.q.size(), size_t(rows * cols));
  ASSERT_EQ(q.scale.size(), size_t(rows));
  for (int64_t r = 0; r < rows; ++r) {
    float mx = 0;
    int qmax = 0;
    for (int64_t j = 0; j < cols; ++j) {
      mx = std::max(mx, std::fabs(w[size_t(r * cols + j)]));
      int v = q.q[size_t(r * cols + j)];
      EXPECT_GE(v, -127);
      EXPECT_LE(v, 127);
      qmax = std::max(qmax, std::abs(v));
    }
    EXPECT_EQ(q.scale[size_t(r)], mx / 127.0f);
    EXPECT_EQ(qmax, 127) << "row " << r << ": the largest weight maps to +-127";
  }
}

TEST(Int8, DequantErrorIsAtMostHalfAStep) {
  const int64_t rows = 16, cols = 1000;
  auto w = random_weights(rows, cols, 5);
  Int8Weights q = quantize_per_channel_s8("w", w.data(), rows, cols);
  std::vector<float> d = dequantize(q);
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t j = 0; j < cols; ++j) {
      float err = std::fabs(d[size_t(r * cols + j)] - w[size_t(r * cols + j)]);
      EXPECT_LE(err, 0.5f * q.scale[size_t(r)] * (1.0f + 1e-5f)) << r << "," << j;
    }
}

TEST(Int8, RoundsHalfToEven) {
  // max 127 -> scale exactly 1, so w / scale is exact and halves are exact halves.
  const float w[] = {127.0f, 2.5f, 3.5f, -2.5f, -3.5f, 0.5f, -0.5f, 1.5f, 126.5f, -127.0f};
  Int8Weights q = quantize_per_channel_s8("w", w, 1, 10);
  EXPECT_EQ(q.scale[0], 1.0f);
  const int want[] = {127, 2, 4, -2, -4, 0, 0, 2, 126, -127};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(int(q.q[size_t(i)]), want[i]) << "w = " << w[i];
}

TEST(Int8, NegatingWeightsNegatesCodes) {
  auto w = random_weights(9, 33, 8);
  std::vector<float> neg(w.size());
  for (size_t i = 0; i < w.size(); ++i) neg[i] = -w[i];
  Int8Weights a = quantize_per_channel_s8("w", w.data(), 9, 33);
  Int8Weights b = quantize_per_channel_s8("w", neg.data(), 9, 33);
  EXPECT_EQ(a.scale, b.scale);
  for (size_t i = 0; i < a.q.size(); ++i) EXPECT_EQ(int(a.q[i]), -int(b.q[i]));
}

TEST(Int8, ZeroAndTinyRowsGetScaleOne) {
  std::vector<float> w = {0, 0, 0, 1e-38f, -1e-40f, 0, 0.5f, -1.0f, 0.25f};
  Int8Weights q = quantize_per_channel_s8("w", w.data(), 3, 3);
  EXPECT_EQ(q.scale[0], 1.0f);
  EXPECT_EQ(q.scale[1], 1.0f);  // max 1e-38 < 127 * FLT_MIN: subnormal scale avoided
  for (int j = 0; j < 6; ++j) EXPECT_EQ(q.q[size_t(j)], 0);
  EXPECT_EQ(q.scale[2], 1.0f / 127.0f);
  EXPECT_EQ(q.q[6], 64);  // 0.5 * 127 = 63.5 -> 64 (even)
  EXPECT_EQ(q.q[7], -127);
  EXPECT_EQ(q.q[8], 32);  // 31.75 -> 32
}

TEST(Int8, NonFiniteWeightIsNamed) {
  std::vector<float> w = {1, 2, 3, 4, std::numeric_limits<float>::quiet_NaN(), 6};
  std::string e;
  try {
    quantize_per_channel_s8("decoder.7.mlp.fc2.weight", w.data(), 2, 3);
  } catch (const Error& x) {
    e = x.what();
  }
  EXPECT_EQ(e.rfind("tensor 'decoder.7.mlp.fc2.weight': row 1 has a non-finite weight", 0), 0u) << e;
  EXPECT_NE(e.find("at column 1"), std::string::npos) << e;
  w[4] = INFINITY;
  EXPECT_THROW(quantize_per_channel_s8("w", w.data(), 2, 3), Error);
}

TEST(Formats, HalfRoundTripsAndBf16WidensExactly) {
  std::mt19937 rng(1);
  std::vector<float> v(5000);
  for (auto& x : v) x = std::ldexp(float(rng() % 2048) / 1024.0f - 1.0f, int(rng() % 30) - 15);
  std::vector<uint16_t> h = to_f16(v), b = to_bf16(v);
  std::vector<float> hv(v.size()), bv(v.size());
  f16_to_f32(h.data(), hv.data(), h.size());
  bf16_to_f32(b.data(), bv.data(), b.size());
  for (size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(h[i], ffvo::f32_to_f16(v[i]));
    EXPECT_EQ(b[i], ffvo::f32_to_bf16(v[i]));
    EXPECT_LE(std::fabs(hv[i] - v[i]), std::fabs(v[i]) * (1.0f / 2048.0f) + 6e-8f);
    EXPECT_LE(std::fabs(bv[i] - v[i]), std::fabs(v[i]) * (1.0f / 256.0f));
  }
  // Every bf16 bit pattern widens to f32 by a 16-bit shift, and narrows back unchanged.
  for (uint32_t p = 0; p < 65536; ++p) {
    uint16_t x = uint16_t(p);
    float f = ffvo::bf16_to_f32(x);
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    ASSERT_EQ(bits, p << 16);
    if (!std::isnan(f)) {
      ASSERT_EQ(ffvo::f32_to_bf16(f), x);
    }
  }
  float out[2];
  const uint16_t src[2] = {0x3f80, 0xc000};
  widen_to_f32(DType::BF16, src, out, 2, "t");
  EXPECT_EQ(out[0], 1.0f);
  EXPECT_EQ(out[1], -2.0f);
  EXPECT_THROW(widen_to_f32(DType::S8, src, out, 2, "t"), Error);
}
