// The colours of colour-by-chunk: sixteen well-separated hues (after Kelly's list of maximum
// contrast, without white, black and the greys of the background, grid and text), so two
// overlapping chunks that disagree show as two surfaces of different colour. Chunk k gets
// palette_colour(k); the palette repeats every kPaletteSize chunks.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

namespace ffvo::viewer {

constexpr size_t kPaletteSize = 16;
std::array<uint8_t, 3> palette_colour(size_t k);

}  // namespace ffvo::viewer
