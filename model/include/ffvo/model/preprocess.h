// Frame pre-processing in front of the network (spec/pi3.md 2.2-2.4): the target-size rules,
// PIL-exact LANCZOS resizing, and conversion to the model's float input. ImageNet
// normalisation is NOT done here: it belongs to the model (pi3 does it inside forward()).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/model/image_io.h"

namespace ffvo::model {

struct Size2 {
  int width = 0, height = 0;
  bool operator==(const Size2& o) const { return width == o.width && height == o.height; }
};

// pi3's default loader: a 255,000-pixel budget on the 14-pixel grid (may up-scale).
Size2 size_pixel_budget(int w0, int h0, int64_t pixel_limit = 255000);
// The evaluation loader: fixed width (518), height rounded to a multiple of 14.
Size2 size_fixed_width(int w0, int h0, int width = 518);

enum class SizeRule { PixelBudget, Width518 };
bool parse_size_rule(const std::string& name, SizeRule* out);  // "pixels" | "518"
Size2 target_size(SizeRule rule, int w0, int h0);

// PIL Image.resize(LANCZOS) on 8-bit RGB, bit-exact (two passes, uint8 intermediate).
RgbImage resize_lanczos(const RgbImage& src, Size2 dst);

// uint8 HWC -> float CHW in [0,1] (value/255, as torchvision ToTensor), appended to out.
void to_chw_float(const RgbImage& img, std::vector<float>* out);

// Constraints a chunk of frames must satisfy before it reaches the network.
struct FrameRequirements {
  int patch = 14;
  int min_patch_rows = 1, min_patch_cols = 1;  // the camera-token grid m_h x m_w
};
// The largest network input check_frame_size accepts, 16x pi3's 255k-pixel budget. The
// width-518 rule scales the height with the aspect ratio, so a narrow, tall frame (a 1x32768
// PNG is a valid file) would otherwise ask for a 518x17M input: tens of gigabytes.
constexpr int64_t kMaxNetworkPixels = int64_t(1) << 22;

// Loads a sequence of frame files into one float tensor (T, 3, H, W). Every frame must have
// the same original size (the first frame's), the target size follows `rule`, and the
// resulting patch grid must hold the camera-token grid. Any violation or unreadable file is
// an ffvo::Error naming the file.
struct FrameBatch {
  Size2 original, size;  // input size of the files, network input size
  int count = 0;
  std::vector<float> chw;  // count * 3 * size.height * size.width
};
FrameBatch load_frames(const std::vector<std::string>& paths, SizeRule rule,
                       const FrameRequirements& req);

// Checks one network-input size against the requirements; throws naming `what`.
void check_frame_size(const std::string& what, Size2 size, const FrameRequirements& req);

}  // namespace ffvo::model
