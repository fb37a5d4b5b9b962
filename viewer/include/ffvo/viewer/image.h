// An 8-bit RGB image, top row first, and PNG files (libpng, written through ffvo::AtomicFile).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace ffvo::viewer {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3
  const uint8_t* pixel(int x, int y) const { return rgb.data() + (size_t(y) * width + x) * 3; }
};

void write_png(const std::string& path, const Image& img);
Image read_png(const std::string& path);  // 8-bit RGB or RGBA (alpha dropped)

}  // namespace ffvo::viewer
