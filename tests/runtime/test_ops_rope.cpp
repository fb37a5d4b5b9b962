// RoPE tables and application against the pi3 / FFVO formulas evaluated directly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/half.h"
#include "ffvo/runtime/ops.h"
#include "ffvo/runtime/thread_pool.h"

namespace {

// Rotate-half pair (a, b) by angle t, in double.
void rotate(double* a, double* b, double t) {
  const double x = *a, y = *b;
  *a = x * std::cos(t) - y * std::sin(t);
  *b = y * std::cos(t) + x * std::sin(t);
}

TEST(Rope2d, MatchesPi3Layout) {
  const int hd = 64, heads = 3;
  const int64_t rows = 13, ld = 3 * heads * hd + 1;
  std::vector<int32_t> pos(size_t(2 * rows));
  for (int64_t r = 0; r < rows; ++r) {
    pos[size_t(2 * r)] = r == 0 ? 0 : int32_t(1 + r / 4);      // (0, 0): a register token
    pos[size_t(2 * r + 1)] = r == 0 ? 0 : int32_t(1 + 7 * r % 37);
  }
  const ffvo::RopeTable t = ffvo::make_rope2d_table(pos.data(), rows, hd, 100.0f);
  std::mt19937 rng(3);
  std::normal_distribution<float> nd;
  std::vector<float> x(size_t(rows * ld));
  for (float& v : x) v = nd(rng);
  auto y = x;
  ffvo::ThreadPool pool(2);
  ffvo::rope_apply_inplace(t, y.data(), ld, rows, heads, 0, &pool);
  for (int64_t r = 0; r < rows; ++r) {
    for (int h = 0; h < heads; ++h) {
      std::vector<double> v(hd);
      for (int c = 0; c < hd; ++c) v[size_t(c)] = x[size_t(r * ld + h * hd + c)];
      for (int half = 0; half < 2; ++half) {  // dims 0..31 by y, 32..63 by x
        const double p = pos[size_t(2 * r + half)];
        for (int k = 0; k < 16; ++k) {
          const double omega = std::pow(100.0, -double(k) / 16.0);  // 100^(-2k/32)
          rotate(&v[size_t(half * 32 + k)], &v[size_t(half * 32 + k + 16)], p * omega);
        }
      }
      for (int c = 0; c < hd; ++c) {
        ASSERT_NEAR(y[size_t(r * ld + h * hd + c)], v[size_t(c)], 2e-5) << "row " << r << " dim " << c;
      }
    }
    for (int64_t c = heads * hd; c < ld; ++c) ASSERT_EQ(y[size_t(r * ld + c)], x[size_t(r * ld + c)]);
  }
  // Position (0, 0) is the identity.
  for (int c = 0; c < heads * hd; ++c) EXPECT_EQ(y[size_t(c)], x[size_t(c)]);
}

TEST(Rope1d, MatchesFfvoTemporalRope) {
  const int hd = 32;
  const int64_t rows = 9;
  std::vector<int32_t> pos(rows);
  for (int64_t r = 0; r < rows; ++r) pos[size_t(r)] = int32_t(r * 11);
  const ffvo::RopeTable t = ffvo::make_rope1d_table(pos.data(), rows, hd, 1000.0f);
  std::vector<float> x(size_t(rows * hd));
  for (size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.37f * float(i));
  auto y = x;
  // Apply to rows 3..8 of the table (table_row0).
  ffvo::rope_apply_inplace(t, y.data() + 3 * hd, hd, rows - 3, 1, 3);
  for (int64_t r = 3; r < rows; ++r) {
    std::vector<double> v(x.begin() + r * hd, x.begin() + (r + 1) * hd);
    for (int k = 0; k < hd / 2; ++k) {
      rotate(&v[size_t(k)], &v[size_t(k + hd / 2)], pos[size_t(r)] * std::pow(1000.0, -2.0 * k / hd));
    }
    for (int c = 0; c < hd; ++c) ASSERT_NEAR(y[size_t(r * hd + c)], v[size_t(c)], 5e-5);
  }
  for (int c = 0; c < 3 * hd; ++c) EXPECT_EQ(y[size_t(c)], x[size_t(c)]);
}

TEST(Rope, Bf16AngleRounding) {
  const int32_t pos[2] = {45, 3};
  const ffvo::RopeTable a = ffvo::make_rope2d_table(pos, 1, 64, 100.0f, false);
  const ffvo::RopeTable b = ffvo::make_rope2d_table(pos, 1, 64, 100.0f, true);
  // angle 45 * 1.0 is exact in bf16; 45 * omega_1 = 33.745 is rounded to 33.75 (spacing 0.25).
  EXPECT_EQ(a.cos_t[0], b.cos_t[0]);
  const float t1 = 45.0f * (1.0f / std::pow(100.0f, 2.0f / 32.0f));
  EXPECT_NEAR(b.cos_t[1], std::cos(double(ffvo::bf16_to_f32(ffvo::f32_to_bf16(t1)))), 1e-7);
  EXPECT_GT(std::fabs(a.cos_t[1] - b.cos_t[1]), 1e-3);
}

TEST(Rope, BadArgumentsThrow) {
  const int32_t pos[2] = {1, 1};
  EXPECT_THROW(ffvo::make_rope2d_table(pos, 1, 30, 100.0f), ffvo::Error);
  EXPECT_THROW(ffvo::make_rope1d_table(pos, 1, 15, 1000.0f), ffvo::Error);
  const ffvo::RopeTable t = ffvo::make_rope1d_table(pos, 2, 16, 1000.0f);
  std::vector<float> x(64);
  EXPECT_THROW(ffvo::rope_apply_inplace(t, x.data(), 16, 3, 1), ffvo::Error);   // rows > table
  EXPECT_THROW(ffvo::rope_apply_inplace(t, x.data(), 8, 2, 1), ffvo::Error);    // stride
  EXPECT_THROW(ffvo::rope_apply_inplace(ffvo::RopeTable{}, x.data(), 16, 1, 1), ffvo::Error);
}

}  // namespace
