// Image and grid resizing that must match the reference pipelines exactly.
//
// 1. Antialiased separable float resize, matching torch F.interpolate(mode='bicubic' or
//    'bilinear', antialias=True, align_corners=False) with an output size (no scale factor):
//    per axis scale = in/out, support = filter_support * max(scale, 1), center = scale*(i+0.5),
//    taps j in [max(0, trunc(center - support + 0.5)), min(in, trunc(center + support + 0.5))),
//    weight K((j - center + 0.5) / max(scale, 1)) normalised over the taps (taps outside the
//    grid are dropped, not clamped). Bicubic: Keys cubic with a = -0.5, support 2; bilinear:
//    triangle, support 1 (spec/pi3.md 3.3, 2.3). Used for pi3's 37x37x1024 position embedding
//    (computed once per resolution) and the evaluation loader's second resize.
//
// 2. PIL-exact LANCZOS for RGB8 images (spec/pi3.md 2.4): horizontal pass first into a u8
//    intermediate, then vertical; weights in double, normalised, converted to 22-bit fixed
//    point rounding half away from zero; accumulation from 2^21, >> 22, clamped to [0, 255].
//    An axis whose size does not change is not resampled (as Pillow skips that pass).
//
// Bad sizes (zero / negative, null buffers) throw ffvo::Error naming the function.
#pragma once
#include <cstdint>
#include <vector>

namespace ffvo {

class ThreadPool;

enum class ResizeFilter : uint8_t { Bilinear = 0, Bicubic = 1 };

// One axis of an antialiased resize: for output index i, taps [first[i], first[i] + count[i])
// with weights w[i * max_taps + t] (normalised, f32 as torch computes them).
struct ResizeAxis {
  int64_t n_in = 0, n_out = 0;
  int max_taps = 0;
  std::vector<int64_t> first;
  std::vector<int> count;
  std::vector<float> w;
};
ResizeAxis make_resize_axis_aa(int64_t n_in, int64_t n_out, ResizeFilter filter);

// [h_in][w_in][channels] f32 -> [h_out][w_out][channels] f32 (channels contiguous, e.g. the
// 37x37x1024 position grid; a CHW image is `channels` = 1 per plane). As torch: horizontal
// pass first into an f32 intermediate [h_in][w_out][C], then vertical; an axis whose size does
// not change is copied, not resampled. out must not overlap in.
void resize_aa_hwc(const float* in, int64_t h_in, int64_t w_in, int64_t channels, float* out,
                   int64_t h_out, int64_t w_out, ResizeFilter filter, ThreadPool* pool = nullptr);

// PIL Image.resize((w_out, h_out), Image.LANCZOS) of an RGB8 image, rows of w*3 bytes
// (strides in bytes: in_stride >= w_in*3, out_stride >= w_out*3).
void resize_lanczos_rgb8(const uint8_t* in, int64_t h_in, int64_t w_in, int64_t in_stride,
                         uint8_t* out, int64_t h_out, int64_t w_out, int64_t out_stride,
                         ThreadPool* pool = nullptr);

}  // namespace ffvo
