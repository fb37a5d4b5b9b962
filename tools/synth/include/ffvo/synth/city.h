// The layout of a synthetic city: a lattice of streets (column and row spacings drawn per
// index from the seed, so the lattice is unbounded and needs no size up front), one road
// cross-section, and the smooth warp that bends the streets. build_city() fills the lattice
// cells in [i0, i1) x [j0, j1) with streets, sidewalks and block contents.
#pragma once
#include <cstdint>

#include "ffvo/synth/textures.h"
#include "ffvo/synth/world_mesh.h"

namespace ffvo::synth {

struct CityLayout {
  uint64_t seed = 0;
  Split split = Split::kTrain;
  int lanes = 1;              // per direction
  double lane_width = 3.4;
  double parking_width = 0;   // parking strip by each curb (0 = none)
  double sidewalk_width = 3;
  double curb_height = 0.15;
  double min_block = 45, max_block = 100;  // spacing of lattice lines
  double height_scale = 1;    // building heights
  Warp warp;
  // Look-alike cities for the adversarial routes (route.h apply_route_city); both off in
  // make_layout, so the training cities are unchanged.
  int repeat_period = 0;      // > 0: block and street contents hashed on lattice indices mod this
  bool single_facade = false; // every building gets the first facade texture and one tint

  // The lattice index a place's contents are hashed on.
  int cell(int i) const { return repeat_period > 0 ? ((i % repeat_period) + repeat_period) % repeat_period : i; }

  double half_width() const { return lanes * lane_width + parking_width; }
  double x(int i) const;      // lattice line positions, x(0) = y(0) = 0
  double y(int j) const;
};

CityLayout make_layout(uint64_t seed, Split split);

// The parts of build_city: streets with their furniture, and the blocks between them.
void build_streets(const CityLayout& city, int i0, int i1, int j0, int j1, WorldMesh* mesh);
void build_blocks(const CityLayout& city, int i0, int i1, int j0, int j1, WorldMesh* mesh);

void build_city(const CityLayout& city, int i0, int i1, int j0, int j1, WorldMesh* mesh);

}  // namespace ffvo::synth
