// Resize kernels against goldens from torch F.interpolate(antialias=True) and Pillow LANCZOS
// (tools/reference/gen_resize_golden.py writes tests/data/runtime/resize_golden.bin).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/resize.h"
#include "ffvo/runtime/thread_pool.h"

namespace {

// The generator's hash (must match gen_resize_golden.py).
uint32_t hash_u32(uint64_t i) {
  uint64_t x = (i * 2654435761ull + 12345ull) & 0xffffffffull;
  x ^= x >> 15;
  x = (x * 0x2C1B3C6Dull) & 0xffffffffull;
  x ^= x >> 12;
  return uint32_t(x);
}

struct Record {
  int kind, filter, h_in, w_in, c, h_out, w_out;
  std::vector<float> f;
  std::vector<uint8_t> u8;
};

std::vector<Record> load_golden() {
  const std::string path = std::string(FFVO_TEST_DATA) + "/runtime/resize_golden.bin";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ffvo::Error(path + ": cannot open");
  std::vector<Record> recs;
  int32_t hdr[7];
  while (in.read(reinterpret_cast<char*>(hdr), sizeof(hdr))) {
    Record r{hdr[0], hdr[1], hdr[2], hdr[3], hdr[4], hdr[5], hdr[6], {}, {}};
    const size_t n = size_t(r.h_out) * size_t(r.w_out) * size_t(r.c);
    if (r.kind == 0) {
      r.f.resize(n);
      in.read(reinterpret_cast<char*>(r.f.data()), std::streamsize(n * 4));
    } else {
      r.u8.resize(n);
      in.read(reinterpret_cast<char*>(r.u8.data()), std::streamsize(n));
    }
    if (!in) throw ffvo::Error(path + ": truncated record");
    recs.push_back(std::move(r));
  }
  return recs;
}

TEST(ResizeAA, MatchesTorchAntialias) {
  const auto recs = load_golden();
  int n = 0;
  ffvo::ThreadPool pool(2);
  for (const Record& r : recs) {
    if (r.kind != 0) continue;
    ++n;
    std::vector<float> in(size_t(r.h_in) * r.w_in * r.c);
    for (size_t i = 0; i < in.size(); ++i) in[i] = float(double(hash_u32(i)) / 4294967296.0 - 0.5);
    std::vector<float> out(r.f.size(), NAN);
    ffvo::resize_aa_hwc(in.data(), r.h_in, r.w_in, r.c, out.data(), r.h_out, r.w_out,
                        r.filter == 1 ? ffvo::ResizeFilter::Bicubic : ffvo::ResizeFilter::Bilinear,
                        &pool);
    double worst = 0;
    for (size_t i = 0; i < out.size(); ++i) worst = std::max(worst, double(std::fabs(out[i] - r.f[i])));
    EXPECT_LE(worst, 1e-5) << r.h_in << "x" << r.w_in << " -> " << r.h_out << "x" << r.w_out
                           << " filter " << r.filter;
    if (r.h_in == r.h_out && r.w_in == r.w_out) {
      EXPECT_EQ(worst, 0.0);
    }
  }
  EXPECT_GE(n, 9);
}

TEST(ResizeAA, WeightsAreNormalisedAndDropOutsideTaps) {
  for (auto f : {ffvo::ResizeFilter::Bicubic, ffvo::ResizeFilter::Bilinear}) {
    for (int64_t out : {1, 5, 19, 37, 66}) {
      const ffvo::ResizeAxis ax = ffvo::make_resize_axis_aa(37, out, f);
      for (int64_t i = 0; i < out; ++i) {
        double s = 0;
        for (int t = 0; t < ax.count[size_t(i)]; ++t) s += ax.w[size_t(i * ax.max_taps + t)];
        EXPECT_NEAR(s, 1.0, 1e-6);
        EXPECT_GE(ax.first[size_t(i)], 0);
        EXPECT_LE(ax.first[size_t(i)] + ax.count[size_t(i)], 37);
      }
    }
  }
}

TEST(ResizeLanczos, BitExactWithPillow) {
  const auto recs = load_golden();
  int n = 0;
  for (const Record& r : recs) {
    if (r.kind != 1) continue;
    ++n;
    std::vector<uint8_t> in(size_t(r.h_in) * r.w_in * 3);
    for (size_t i = 0; i < in.size(); ++i) in[i] = uint8_t(hash_u32(i) >> 24);
    // Padded strides exercise the stride arguments.
    const int64_t in_stride = r.w_in * 3 + 5, out_stride = r.w_out * 3 + 7;
    std::vector<uint8_t> inp(size_t(r.h_in) * in_stride, 0);
    for (int y = 0; y < r.h_in; ++y) std::memcpy(&inp[size_t(y) * in_stride], &in[size_t(y) * r.w_in * 3], size_t(r.w_in) * 3);
    std::vector<uint8_t> out(size_t(r.h_out) * out_stride, 0);
    ffvo::ThreadPool pool(2);
    ffvo::resize_lanczos_rgb8(inp.data(), r.h_in, r.w_in, in_stride, out.data(), r.h_out, r.w_out,
                              out_stride, &pool);
    int64_t bad = 0;
    for (int y = 0; y < r.h_out; ++y) {
      for (int x = 0; x < r.w_out * 3; ++x) {
        bad += out[size_t(y) * out_stride + x] != r.u8[size_t(y) * r.w_out * 3 + x];
      }
    }
    EXPECT_EQ(bad, 0) << r.h_in << "x" << r.w_in << " -> " << r.h_out << "x" << r.w_out;
  }
  EXPECT_GE(n, 7);
}

TEST(Resize, BadArgumentsThrow) {
  std::vector<float> f(16);
  std::vector<uint8_t> u(48);
  EXPECT_THROW(ffvo::resize_aa_hwc(f.data(), 0, 4, 1, f.data(), 2, 2, ffvo::ResizeFilter::Bicubic), ffvo::Error);
  EXPECT_THROW(ffvo::resize_aa_hwc(nullptr, 4, 4, 1, f.data(), 2, 2, ffvo::ResizeFilter::Bicubic), ffvo::Error);
  EXPECT_THROW(ffvo::resize_lanczos_rgb8(u.data(), 4, 4, 11, u.data(), 2, 2, 6), ffvo::Error);
  EXPECT_THROW(ffvo::resize_lanczos_rgb8(u.data(), 4, 4, 12, u.data(), 2, -1, 6), ffvo::Error);
}

}  // namespace
