// The viewer's images are the product's 8-bit RGB images (top row first), read and written by
// its one PNG module (ffvo/model/image_io.h, library ffvo_image_io: libpng, atomic writes).
#pragma once
#include "ffvo/model/image_io.h"

namespace ffvo::viewer {

using Image = model::RgbImage;
using model::read_png;  // any PNG as 8-bit RGB (alpha dropped); not a PNG: an error naming it
using model::write_png;

}  // namespace ffvo::viewer
