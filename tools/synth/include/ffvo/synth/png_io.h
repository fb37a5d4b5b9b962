// PNG encoding and decoding in memory (libpng): 8-bit RGB / grey and 16-bit grey, the formats
// of a KITTI-like sequence. Encoding is deterministic (fixed zlib level and filters).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace ffvo::synth {

// `channels` 1 or 3; 8-bit samples.
std::string encode_png8(int width, int height, int channels, const uint8_t* data);
// One channel, 16-bit samples in host order (written big-endian as PNG requires).
std::string encode_png16(int width, int height, const uint16_t* data);

struct DecodedPng {
  int width = 0, height = 0, channels = 0, bit_depth = 0;
  std::vector<uint16_t> samples;  // row-major, interleaved channels, in host order
};
// Throws ffvo::Error naming `what` (a path, say) when the data is not a PNG it can read.
DecodedPng decode_png(const std::string& bytes, const std::string& what);

}  // namespace ffvo::synth
