// The product's one PNG / JPEG module (library ffvo_image_io: libpng and libjpeg, no OpenCV,
// so the vehicle build stays small). The network's input frames, the viewer's renders and
// screenshots, the trajectory plots, the synthetic sequences and the depth exports all read and
// write images through it. Reading for the network is always 8-bit RGB, as PIL's .convert("RGB")
// gives it to pi3's loader: grey is replicated to 3 channels, palettes are expanded, 16-bit
// samples keep their high byte, alpha is dropped (not composited). Every write goes through
// ffvo::AtomicFile (temporary name, then rename); every error names the file.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace ffvo::model {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // [height][width][3], row-major, top row first
  const uint8_t* pixel(int x, int y) const { return rgb.data() + (size_t(y) * width + x) * 3; }
};

struct Grey16Image {
  int width = 0, height = 0;
  std::vector<uint16_t> samples;  // [height][width], host byte order
};

// Reads a PNG or JPEG (chosen by the file's magic bytes, not its name). Throws ffvo::Error
// naming the file for anything unreadable: missing, truncated, corrupt, unsupported format.
RgbImage read_image(const std::string& path);
// The same for a file that must be a PNG (renders, screenshots): a JPEG is refused too.
RgbImage read_png(const std::string& path);

// Reads a one-channel 16-bit PNG (depth maps) with its samples as stored; any other PNG (8-bit,
// colour) or a file that is not a PNG is an error naming the file.
Grey16Image read_png_grey16(const std::string& path);

// Small files (zlib level 6, adaptive filters) for renders and plots; Fast (level 2, the Sub
// filter) for frames written as fast as they render. Both are deterministic: the same pixels
// give the same bytes.
enum class PngCompression { Small, Fast };

// Sample pointers hold width * height pixels, row-major, top row first. A size below 1 or a
// null pointer is refused (naming the file).
void write_png_rgb8(const std::string& path, int width, int height, const uint8_t* rgb,
                    PngCompression c = PngCompression::Small);
void write_png_grey8(const std::string& path, int width, int height, const uint8_t* grey,
                     PngCompression c = PngCompression::Small);
// Host-order samples, stored big-endian as PNG requires.
void write_png_grey16(const std::string& path, int width, int height, const uint16_t* grey,
                      PngCompression c = PngCompression::Small);

// 8-bit RGB; the buffer must match the size.
void write_png(const std::string& path, const RgbImage& img, PngCompression c = PngCompression::Small);

}  // namespace ffvo::model
