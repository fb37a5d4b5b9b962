// Decoding of the input frames: PNG and JPEG through libpng / libjpeg only (no OpenCV), so
// the vehicle build stays small. The result is always 8-bit RGB, as PIL's .convert("RGB")
// gives it to pi3's loader: grey is replicated to 3 channels, palettes are expanded, 16-bit
// samples keep their high byte, alpha is dropped (not composited).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace ffvo::model {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // [height][width][3], row-major
};

// Reads a PNG or JPEG (chosen by the file's magic bytes, not its name). Throws ffvo::Error
// naming the file for anything unreadable: missing, truncated, corrupt, unsupported format.
RgbImage read_image(const std::string& path);

// Writes 8-bit RGB as PNG (tests and debugging dumps); through an atomic temp-then-rename.
void write_png(const std::string& path, const RgbImage& img);

}  // namespace ffvo::model
