#include "ffvo/viewer/palette.h"

namespace ffvo::viewer {

std::array<uint8_t, 3> palette_colour(size_t k) {
  // Neighbours in the list differ in hue by a wide step: consecutive chunks (the pairs that
  // overlap) never get similar colours.
  static const uint8_t kColours[kPaletteSize][3] = {
      {255, 179, 0},  {128, 62, 117}, {0, 160, 200},  {166, 189, 215}, {193, 0, 32},  {206, 162, 98},
      {0, 125, 52},   {246, 118, 142}, {0, 83, 138},  {255, 122, 92},  {83, 55, 122}, {220, 120, 255},
      {179, 40, 81},  {244, 200, 0},  {127, 24, 13},  {147, 170, 0}};
  const uint8_t* c = kColours[k % kPaletteSize];
  return {{c[0], c[1], c[2]}};
}

}  // namespace ffvo::viewer
