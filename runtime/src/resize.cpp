// Antialiased float resize (torch F.interpolate antialias=True) and PIL-exact LANCZOS for RGB8.
// Both are separable; the weights of an axis are computed once per (n_in, n_out) and reused for
// every row / channel. The arithmetic mirrors the reference implementations operation by
// operation (float vs double at the same places), because the targets are 1e-5 (torch) and
// bit-exact (PIL).
#include "ffvo/runtime/resize.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/thread_pool.h"

namespace ffvo {
namespace {

// Filters evaluated in double, as torch's aa filters (double literals promote the float x).
double aa_filter(ResizeFilter f, double x) {
  if (x < 0.0) x = -x;
  if (f == ResizeFilter::Bilinear) return x < 1.0 ? 1.0 - x : 0.0;
  const double a = -0.5;  // Keys
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1.0;
  if (x < 2.0) return (((x - 5.0) * x + 8.0) * x - 4.0) * a;
  return 0.0;
}

void check_size(const char* fn, const char* what, int64_t v) {
  if (v <= 0) throw Error(std::string(fn) + ": " + what + " must be positive, got " + std::to_string(v));
}

// PIL's Lanczos-3 kernel.
double sinc(double x) {
  if (x == 0.0) return 1.0;
  x *= M_PI;
  return std::sin(x) / x;
}
double lanczos3(double x) { return (-3.0 <= x && x < 3.0) ? sinc(x) * sinc(x / 3.0) : 0.0; }

constexpr int kPilPrecisionBits = 32 - 8 - 2;  // 22, as Pillow's Resample.c

// One axis of PIL's resample: bounds and fixed-point weights.
struct PilAxis {
  int ksize = 0;
  std::vector<int> xmin, xcount;
  std::vector<int32_t> k;  // [out][ksize]
};

PilAxis make_pil_axis(int64_t in_size, int64_t out_size) {
  PilAxis a;
  const double scale = double(in_size) / double(out_size);
  const double filterscale = std::max(scale, 1.0);
  const double support = 3.0 * filterscale;
  a.ksize = int(std::ceil(support)) * 2 + 1;
  a.xmin.resize(size_t(out_size));
  a.xcount.resize(size_t(out_size));
  a.k.assign(size_t(out_size) * size_t(a.ksize), 0);
  std::vector<double> w(size_t(a.ksize));
  for (int64_t xx = 0; xx < out_size; ++xx) {
    const double center = (double(xx) + 0.5) * scale;
    const double ss = 1.0 / filterscale;
    int xmin = int(center - support + 0.5);
    if (xmin < 0) xmin = 0;
    int xmax = int(center + support + 0.5);
    if (xmax > in_size) xmax = int(in_size);
    xmax -= xmin;
    double ww = 0.0;
    for (int x = 0; x < xmax; ++x) {
      w[size_t(x)] = lanczos3((double(x) + double(xmin) - center + 0.5) * ss);
      ww += w[size_t(x)];
    }
    for (int x = 0; x < xmax; ++x) {
      double v = ww != 0.0 ? w[size_t(x)] / ww : w[size_t(x)];
      // Round half away from zero into 22 fractional bits.
      v *= double(1 << kPilPrecisionBits);
      a.k[size_t(xx) * size_t(a.ksize) + size_t(x)] = v < 0 ? int32_t(-0.5 + v) : int32_t(0.5 + v);
    }
    a.xmin[size_t(xx)] = xmin;
    a.xcount[size_t(xx)] = xmax;
  }
  return a;
}

inline uint8_t pil_clip8(int64_t acc) {
  const int64_t v = acc >> kPilPrecisionBits;  // arithmetic shift: floor, as Pillow
  return uint8_t(v < 0 ? 0 : (v > 255 ? 255 : v));
}

}  // namespace

ResizeAxis make_resize_axis_aa(int64_t n_in, int64_t n_out, ResizeFilter filter) {
  check_size("make_resize_axis_aa", "input size", n_in);
  check_size("make_resize_axis_aa", "output size", n_out);
  ResizeAxis ax;
  ax.n_in = n_in;
  ax.n_out = n_out;
  const float interp_half = filter == ResizeFilter::Bilinear ? 1.0f : 2.0f;
  const float scale = float(n_in) / float(n_out);
  const float support = scale >= 1.0f ? interp_half * scale : interp_half;
  const float invscale = scale >= 1.0f ? 1.0f / scale : 1.0f;
  ax.max_taps = int(std::ceil(support)) * 2 + 1;
  ax.first.resize(size_t(n_out));
  ax.count.resize(size_t(n_out));
  ax.w.assign(size_t(n_out) * size_t(ax.max_taps), 0.0f);
  for (int64_t i = 0; i < n_out; ++i) {
    const float center = scale * (float(i) + 0.5f);
    const int64_t xmin = std::max<int64_t>(int64_t(center - support + 0.5f), 0);
    const int64_t xsize = std::min<int64_t>(int64_t(center + support + 0.5f), n_in) - xmin;
    float* w = ax.w.data() + size_t(i) * size_t(ax.max_taps);
    float total = 0.0f;
    for (int64_t j = 0; j < xsize; ++j) {
      const double arg = (double(j + xmin) - double(center) + 0.5) * double(invscale);
      w[j] = float(aa_filter(filter, arg));
      total += w[j];
    }
    if (total != 0.0f) {
      for (int64_t j = 0; j < xsize; ++j) w[j] /= total;
    }
    ax.first[size_t(i)] = xmin;
    ax.count[size_t(i)] = int(xsize);
  }
  return ax;
}

void resize_aa_hwc(const float* in, int64_t h_in, int64_t w_in, int64_t channels, float* out,
                   int64_t h_out, int64_t w_out, ResizeFilter filter, ThreadPool* pool) {
  const char* fn = "resize_aa_hwc";
  check_size(fn, "input height", h_in);
  check_size(fn, "input width", w_in);
  check_size(fn, "channels", channels);
  check_size(fn, "output height", h_out);
  check_size(fn, "output width", w_out);
  if (!in || !out) throw Error(std::string(fn) + ": null buffer");
  const int64_t C = channels;
  // Horizontal pass (skipped when the width is unchanged), f32 accumulation in tap order.
  std::vector<float> mid;
  const float* src = in;
  if (w_out != w_in) {
    const ResizeAxis ax = make_resize_axis_aa(w_in, w_out, filter);
    mid.assign(size_t(h_in * w_out * C), 0.0f);
    parallel_for(pool, h_in, [&](int64_t y, int) {
      for (int64_t x = 0; x < w_out; ++x) {
        const float* w = ax.w.data() + size_t(x) * size_t(ax.max_taps);
        const float* s = in + (y * w_in + ax.first[size_t(x)]) * C;
        float* d = mid.data() + (y * w_out + x) * C;
        for (int64_t c = 0; c < C; ++c) d[c] = s[c] * w[0];
        for (int t = 1; t < ax.count[size_t(x)]; ++t) {
          for (int64_t c = 0; c < C; ++c) d[c] += s[t * C + c] * w[t];
        }
      }
    });
    src = mid.data();
  }
  if (h_out == h_in) {
    std::memcpy(out, src, size_t(h_out * w_out * C) * sizeof(float));
    return;
  }
  const ResizeAxis ay = make_resize_axis_aa(h_in, h_out, filter);
  const int64_t row = w_out * C;
  parallel_for(pool, h_out, [&](int64_t y, int) {
    const float* w = ay.w.data() + size_t(y) * size_t(ay.max_taps);
    const float* s = src + ay.first[size_t(y)] * row;
    float* d = out + y * row;
    for (int64_t i = 0; i < row; ++i) d[i] = s[i] * w[0];
    for (int t = 1; t < ay.count[size_t(y)]; ++t) {
      for (int64_t i = 0; i < row; ++i) d[i] += s[t * row + i] * w[t];
    }
  });
}

void resize_lanczos_rgb8(const uint8_t* in, int64_t h_in, int64_t w_in, int64_t in_stride,
                         uint8_t* out, int64_t h_out, int64_t w_out, int64_t out_stride,
                         ThreadPool* pool) {
  const char* fn = "resize_lanczos_rgb8";
  check_size(fn, "input height", h_in);
  check_size(fn, "input width", w_in);
  check_size(fn, "output height", h_out);
  check_size(fn, "output width", w_out);
  if (!in || !out) throw Error(std::string(fn) + ": null buffer");
  if (in_stride < w_in * 3 || out_stride < w_out * 3) {
    throw Error(std::string(fn) + ": row stride shorter than width * 3");
  }
  if (h_in > (int64_t(1) << 24) || w_in > (int64_t(1) << 24) || h_out > (int64_t(1) << 24) ||
      w_out > (int64_t(1) << 24)) {
    throw Error(std::string(fn) + ": image side above 16M pixels");
  }
  // Horizontal pass first into a u8 intermediate (as Pillow), skipped for an unchanged width.
  std::vector<uint8_t> mid;
  const uint8_t* src = in;
  int64_t src_stride = in_stride;
  if (w_out != w_in) {
    const PilAxis ax = make_pil_axis(w_in, w_out);
    mid.resize(size_t(h_in * w_out * 3));
    parallel_for(pool, h_in, [&](int64_t y, int) {
      const uint8_t* s = in + y * in_stride;
      uint8_t* d = mid.data() + y * w_out * 3;
      for (int64_t x = 0; x < w_out; ++x) {
        const int32_t* k = ax.k.data() + size_t(x) * size_t(ax.ksize);
        const uint8_t* p = s + int64_t(ax.xmin[size_t(x)]) * 3;
        int64_t a0 = 1 << (kPilPrecisionBits - 1), a1 = a0, a2 = a0;
        for (int t = 0; t < ax.xcount[size_t(x)]; ++t) {
          a0 += int64_t(p[3 * t + 0]) * k[t];
          a1 += int64_t(p[3 * t + 1]) * k[t];
          a2 += int64_t(p[3 * t + 2]) * k[t];
        }
        d[3 * x + 0] = pil_clip8(a0);
        d[3 * x + 1] = pil_clip8(a1);
        d[3 * x + 2] = pil_clip8(a2);
      }
    });
    src = mid.data();
    src_stride = w_out * 3;
  }
  if (h_out == h_in) {
    for (int64_t y = 0; y < h_out; ++y) std::memcpy(out + y * out_stride, src + y * src_stride, size_t(w_out * 3));
    return;
  }
  const PilAxis ay = make_pil_axis(h_in, h_out);
  parallel_for(pool, h_out, [&](int64_t y, int) {
    const int32_t* k = ay.k.data() + size_t(y) * size_t(ay.ksize);
    const uint8_t* s = src + int64_t(ay.xmin[size_t(y)]) * src_stride;
    uint8_t* d = out + y * out_stride;
    for (int64_t i = 0; i < w_out * 3; ++i) {
      int64_t acc = 1 << (kPilPrecisionBits - 1);
      for (int t = 0; t < ay.xcount[size_t(y)]; ++t) acc += int64_t(s[t * src_stride + i]) * k[t];
      d[i] = pil_clip8(acc);
    }
  });
}

}  // namespace ffvo
