// Target-size rules and frame loading (spec/pi3.md 2.2, 2.3).
#include "ffvo/model/preprocess.h"

#include <cfenv>
#include <cmath>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/resize.h"

namespace ffvo::model {
namespace {

// Python's round(): to nearest, ties to even (rint under the default rounding mode).
long python_round(double x) {
  std::fesetround(FE_TONEAREST);
  return std::lrint(x);
}

std::string size_str(Size2 s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

}  // namespace

Size2 size_pixel_budget(int w0, int h0, int64_t pixel_limit) {
  if (w0 <= 0 || h0 <= 0) throw Error("size_pixel_budget: invalid image size");
  double s = std::sqrt(double(pixel_limit) / (double(w0) * double(h0)));
  double wt = w0 * s, ht = h0 * s;
  long k = python_round(wt / 14.0), m = python_round(ht / 14.0);
  while ((14 * k) * (14 * m) > pixel_limit) {
    if (double(k) / double(m) > wt / ht) --k; else --m;
  }
  return {int(14 * std::max(1L, k)), int(14 * std::max(1L, m))};
}

Size2 size_fixed_width(int w0, int h0, int width) {
  if (w0 <= 0 || h0 <= 0 || width < 14) throw Error("size_fixed_width: invalid image size");
  long h = python_round(double(h0) * width / double(w0) / 14.0) * 14;
  // The evaluation loader then crops both sides down to the 14-grid (identity for 518).
  int wf = width / 14 * 14;
  return {wf, int(std::max(14L, h))};
}

bool parse_size_rule(const std::string& name, SizeRule* out) {
  if (name == "pixels" || name == "255k") { *out = SizeRule::PixelBudget; return true; }
  if (name == "518" || name == "width518") { *out = SizeRule::Width518; return true; }
  return false;
}

Size2 target_size(SizeRule rule, int w0, int h0) {
  return rule == SizeRule::PixelBudget ? size_pixel_budget(w0, h0) : size_fixed_width(w0, h0);
}

void to_chw_float(const RgbImage& img, std::vector<float>* out) {
  size_t plane = size_t(img.width) * img.height;
  size_t base = out->size();
  out->resize(base + 3 * plane);
  float* dst = out->data() + base;
  for (size_t p = 0; p < plane; ++p)
    for (int c = 0; c < 3; ++c) dst[c * plane + p] = float(img.rgb[p * 3 + c]) / 255.0f;
}

void check_frame_size(const std::string& what, Size2 size, const FrameRequirements& req) {
  if (size.width % req.patch || size.height % req.patch || size.width <= 0 || size.height <= 0)
    throw file_error(what, "network input " + size_str(size) + " is not a multiple of the patch " +
                               std::to_string(req.patch));
  if (int64_t(size.width) * size.height > kMaxNetworkPixels)
    throw file_error(what, "network input " + size_str(size) + " is larger than " +
                               std::to_string(kMaxNetworkPixels) + " pixels (is the frame's aspect ratio sane?)");
  int h = size.height / req.patch, w = size.width / req.patch;
  if (h < req.min_patch_rows || w < req.min_patch_cols)
    throw file_error(what, "frame size " + size_str(size) + " gives a " + std::to_string(h) + "x" +
                               std::to_string(w) + " patch grid, smaller than the " +
                               std::to_string(req.min_patch_rows) + "x" +
                               std::to_string(req.min_patch_cols) + " camera-token grid");
}

FrameBatch load_frames(const std::vector<std::string>& paths, SizeRule rule,
                       const FrameRequirements& req) {
  FrameBatch b;
  if (paths.empty()) throw Error("load_frames: no frames given");
  for (const auto& p : paths) {
    RgbImage img = read_image(p);
    Size2 orig{img.width, img.height};
    if (b.count == 0) {
      b.original = orig;
      b.size = target_size(rule, orig.width, orig.height);
      check_frame_size(p, b.size, req);
      b.chw.reserve(paths.size() * 3 * size_t(b.size.width) * b.size.height);
    } else if (!(orig == b.original)) {
      throw file_error(p, "frame size " + size_str(orig) + " differs from the first frame's " +
                              size_str(b.original) + " (" + paths[0] + ")");
    }
    if (orig == b.size) to_chw_float(img, &b.chw);
    else to_chw_float(resize_lanczos(img, b.size), &b.chw);
    ++b.count;
  }
  return b;
}

}  // namespace ffvo::model

namespace ffvo::model {

RgbImage resize_lanczos(const RgbImage& src, Size2 dst) {
  RgbImage out;
  out.width = dst.width;
  out.height = dst.height;
  out.rgb.resize(size_t(dst.width) * dst.height * 3);
  resize_lanczos_rgb8(src.rgb.data(), src.height, src.width, int64_t(src.width) * 3,
                      out.rgb.data(), dst.height, dst.width, int64_t(dst.width) * 3, nullptr);
  return out;
}

}  // namespace ffvo::model
