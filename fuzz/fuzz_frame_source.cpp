// libFuzzer target: the frame-folder side of the `ffvo run` input path (tools/ffvo/
// frame_source.cpp): a KITTI sequence's times.txt or a TUM folder's rgb.txt taken from the
// input, a frame selection (start/end/stride) from its first bytes, then every selected frame
// read. The result is frames or an ffvo::Error. The input's lines also check natural_less, the
// order of an image folder, for a strict weak ordering (std::sort with a broken comparator
// reads out of bounds).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ffvo/model/image_io.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/pipeline/frame_source.h"
#include "fuzz_scratch_dir.h"

namespace {

constexpr int kFrames = 3;

// Once per process: kitti/image_2/00000{0,1,2}.png and tum/rgb/{0,1,2}.png (tiny RGB frames).
void make_folders(const std::string& root) {
  ffvo::model::RgbImage img;
  img.width = 4;
  img.height = 2;
  img.rgb.assign(4 * 2 * 3, 128);
  ffvo::make_dirs(root + "/kitti/image_2");
  ffvo::make_dirs(root + "/tum/rgb");
  for (int i = 0; i < kFrames; ++i) {
    ffvo::model::write_png(root + "/kitti/image_2/00000" + std::to_string(i) + ".png", img);
    ffvo::model::write_png(root + "/tum/rgb/" + std::to_string(i) + ".png", img);
  }
}

void check_order(const std::vector<std::string>& s) {
  using ffvo::natural_less;
  for (size_t i = 0; i < s.size(); ++i) {
    if (natural_less(s[i], s[i])) std::abort();
    for (size_t j = 0; j < s.size(); ++j) {
      if (natural_less(s[i], s[j]) && natural_less(s[j], s[i])) std::abort();
      for (size_t k = 0; k < s.size(); ++k)
        if (natural_less(s[i], s[j]) && natural_less(s[j], s[k]) && !natural_less(s[i], s[k])) std::abort();
    }
  }
}

// rgb.txt may name any path; reading one outside the scratch folder (a FIFO, /dev/stdin) would
// only test the harness's environment, so those frames are not opened.
bool inside(const std::string& name) {
  return !name.empty() && name.find("..") == std::string::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static FuzzScratchDir scratch;
  static bool made = false;
  if (!scratch.ok()) return 0;
  if (!made) {
    make_folders(scratch.path());
    made = true;
  }
  if (size < 4) return 0;
  bool tum = data[0] & 1;
  ffvo::FrameSelection sel;
  sel.start = data[1] % 5;
  sel.end = int(data[2] % 6) - 1;  // -1: to the end
  sel.stride = int(data[3] % 4);   // 0 is invalid: must be an Error
  std::string text(reinterpret_cast<const char*>(data) + 4, size - 4);

  std::vector<std::string> lines;
  for (size_t b = 0; b <= text.size() && lines.size() < 8;) {
    size_t e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    lines.push_back(text.substr(b, e - b));
    b = e + 1;
  }
  check_order(lines);

  std::string dir = scratch.path() + (tum ? "/tum" : "/kitti");
  ffvo::write_file_atomic(dir + (tum ? "/rgb.txt" : "/times.txt"), text);
  try {
    auto src = ffvo::open_frame_source(dir, sel);
    if (src->size() <= 0) std::abort();  // an empty selection must be an Error
    for (int64_t i = 0; i < src->size(); ++i) {
      if (src->source_index(i) < 0) std::abort();
      (void)src->timestamp(i);
      std::string name = src->frame_name(i);
      if (!inside(name.substr(dir.size()))) continue;
      try {
        (void)src->read(i);
      } catch (const ffvo::Error&) {
      }
    }
  } catch (const ffvo::Error&) {
  }
  return 0;
}
