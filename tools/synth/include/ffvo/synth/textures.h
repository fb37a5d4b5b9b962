// Procedural textures of the synthetic world, generated on the CPU from a seed. Fine,
// high-contrast detail (asphalt grain, tile joints, bricks, windows) matters: it is what lets a
// network see motion. The split picks the colour palettes, so held-out sequences also differ
// in appearance, not only in layout.
#pragma once
#include <cstdint>
#include <vector>

#include "ffvo/viewer/mesh_renderer.h"

namespace ffvo::synth {

enum class Split { kTrain, kTest };

// What a surface is made of; each has one texture and a size in metres that one texture tile
// covers (texture_metres), so geometry can set texture coordinates in metres / tile.
enum Material : int {
  kAsphalt, kPaint, kSidewalk, kCurb, kGrass, kGravel, kRoof,
  kFacade0, kFacade1, kFacade2, kFacade3, kFacade4, kFacade5, kFacade6, kFacade7,
  kWallBrick, kWallConcrete, kBark, kFoliage, kCarPaint, kCarGlass, kMetal, kTire, kHedge,
  kMaterialCount
};
constexpr int kFacadeCount = 8;

// Size of one texture tile in metres (u, v). For facades a tile is 4 window modules by 4
// floors; the module size is part of the facade's style.
struct TileSize { double u, v; };

struct TextureSet {
  std::vector<gl::TextureImage> images;  // indexed by Material
  std::vector<TileSize> tile;            // indexed by Material
};

TextureSet make_textures(uint64_t seed, Split split);

}  // namespace ffvo::synth
