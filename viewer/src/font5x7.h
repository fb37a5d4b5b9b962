// A built-in 5x7 bitmap font for the legend and the scale bar (no font files to find at run
// time). Rows top to bottom; bit 4 is the leftmost column.
#pragma once
#include <cstdint>

namespace ffvo::viewer {

// The glyph for c, or null when the font lacks it (lower case falls back to upper case,
// except 'm' and 'k', which the unit labels need).
const uint8_t* glyph5x7(char c);

}  // namespace ffvo::viewer
