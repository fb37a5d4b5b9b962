// The product's one bitmap font (library ffvo_image_io): 5x7 glyphs for the viewer's legend and
// scale bar and the trajectory plots' scale label, built in so that no font file has to be
// found at run time. Rows top to bottom; bit 4 is the leftmost column.
#pragma once
#include <cstdint>

namespace ffvo::model {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7;

// The glyph for c (kGlyphHeight rows), or null when the font lacks it (lower case falls back to
// upper case, except 'm', 'k' and 'x', which unit labels need).
const uint8_t* glyph5x7(char c);

}  // namespace ffvo::model
