// Objects placed in the city (all in lattice space, see world_mesh.h): buildings and walls
// (warped with the streets), cars, trees, street lamps and traffic lights (rigid).
#pragma once
#include <cstdint>

#include "ffvo/synth/rng.h"
#include "ffvo/synth/textures.h"
#include "ffvo/synth/world_mesh.h"

namespace ffvo::synth {

// An axis-aligned footprint [x0, x1] x [y0, y1] in lattice space.
struct Footprint {
  double x0, y0, x1, y1;
  bool overlaps(const Footprint& o, double margin = 0) const {
    return x0 < o.x1 + margin && o.x0 < x1 + margin && y0 < o.y1 + margin && o.y0 < y1 + margin;
  }
};

void add_building(WorldMesh* mesh, const Footprint& f, double base_z, double height, Material facade,
                  Rgba tint, Rng& rng);
void add_wall(WorldMesh* mesh, const Footprint& f, double base_z, double height, Material m, Rgba tint);
// A parked or standing car centred at `frame` (heading along its length).
void add_car(WorldMesh* mesh, const ObjectFrame& frame, Split split, Rng& rng);
void add_tree(WorldMesh* mesh, const ObjectFrame& frame, Rng& rng);
// A lamp post whose arm points along the frame's +y (towards the road).
void add_lamp(WorldMesh* mesh, const ObjectFrame& frame, Rng& rng);
void add_traffic_light(WorldMesh* mesh, const ObjectFrame& frame);
void add_sign(WorldMesh* mesh, const ObjectFrame& frame, Rng& rng);

}  // namespace ffvo::synth
