// libFuzzer target: the image input path of `ffvo run` - PNG/JPEG decode (model::read_image),
// the network-input size rule and its check, the PIL-exact LANCZOS resize and the float
// conversion, in the order ffvo::Pipeline::push (pipeline/src/pipeline.cpp) applies them. Any input
// must give either a frame tensor of the checked size or an ffvo::Error; never a crash, an
// out-of-bounds access or an allocation beyond libFuzzer's -rss_limit_mb.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "ffvo/model/image_io.h"
#include "ffvo/model/preprocess.h"
#include "ffvo/runtime/error.h"
#include "fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzInputFile in(data, size);
  if (!in.ok()) return 0;
  ffvo::model::RgbImage img;
  try {
    img = ffvo::model::read_image(in.path());
  } catch (const ffvo::Error&) {
    return 0;
  }
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != size_t(img.width) * size_t(img.height) * 3) {
    std::fprintf(stderr, "fuzz_image: decoded buffer does not match %dx%d\n", img.width, img.height);
    std::abort();
  }
  // The CLI's rule: --width (any multiple of 14) and the model's default requirements. The width
  // comes from the input's last byte, 14..70: the size rule and the resize take the same paths at
  // 70 as at 518, and a LANCZOS resize to 518 under ASan held the first runs to ~2 exec/s.
  int width = 14 * (1 + data[size - 1] % 5);
  ffvo::model::FrameRequirements req;
  ffvo::model::Size2 o{img.width, img.height}, s;
  try {
    s = ffvo::model::size_fixed_width(o.width, o.height, width);
    ffvo::model::check_frame_size(in.path(), s, req);
  } catch (const ffvo::Error&) {
    return 0;
  }
  // A valid tall input (1 x 4000) asks for a network input of up to kMaxNetworkPixels; resizing
  // to that takes ~50 ms under ASan and covers nothing a small one does not, so larger outputs
  // stop after the size check (which is what guards the CLI against them).
  if (size_t(s.width) * size_t(s.height) > (size_t(1) << 16)) return 0;
  ffvo::model::RgbImage r = (o == s) ? img : ffvo::model::resize_lanczos(img, s);
  std::vector<float> chw;
  ffvo::model::to_chw_float(r, &chw);
  if (chw.size() != size_t(s.width) * size_t(s.height) * 3) std::abort();
  return 0;
}
