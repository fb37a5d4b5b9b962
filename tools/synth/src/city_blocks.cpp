// What fills the lattice cells between streets: rows of buildings, parks, parking lots.
#include <algorithm>
#include <cmath>
#include <vector>

#include "ffvo/synth/city.h"
#include "ffvo/synth/props.h"

namespace ffvo::synth {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

const Rgba kWhite{255, 255, 255, 255};

void ground(WorldMesh* mesh, const Footprint& f, double z, Material m, double piece) {
  const Vector3d p[4] = {{f.x0, f.y0, z}, {f.x1, f.y0, z}, {f.x1, f.y1, z}, {f.x0, f.y1, z}};
  const Vector2d uv[4] = {{f.x0, f.y0}, {f.x1, f.y0}, {f.x1, f.y1}, {f.x0, f.y1}};
  const Rgba t[4] = {kWhite, kWhite, kWhite, kWhite};
  mesh->warped_quad(m, p, uv, t, piece);
}

Rgba building_tint(Rng& rng) {
  double b = rng.uniform(0.82, 1.08);
  return shade({uint8_t(std::lround(255 * rng.uniform(0.93, 1.0))), uint8_t(std::lround(255 * rng.uniform(0.93, 1.0))),
                uint8_t(std::lround(255 * rng.uniform(0.93, 1.0))), 255},
               b);
}

// Buildings along the four sides of the block, fronts on the block edge (or set back a
// little), with gaps that walls sometimes close.
void building_row(const CityLayout& city, WorldMesh* mesh, const Footprint& b, Rng& rng) {
  const double ch = city.curb_height;
  static const double ranges[3][2] = {{5, 12}, {9, 24}, {16, 48}};
  double u = rng.uniform();
  const double* hr = ranges[u < 0.4 ? 0 : (u < 0.82 ? 1 : 2)];
  const double hmin = hr[0] * city.height_scale, hmax = hr[1] * city.height_scale;
  const double bw = b.x1 - b.x0, bd = b.y1 - b.y0;
  std::vector<Footprint> placed;
  for (int side = 0; side < 4; ++side) {
    // Along-side range and inward direction; sides: south, east, north, west.
    const bool horizontal = side % 2 == 0;
    const double len = horizontal ? bw : bd;
    const double depth_room = (horizontal ? bd : bw) / 2 - 0.5;
    double pos = 0;
    while (pos < len - 4) {
      double w = std::min(rng.uniform(8, 24), len - pos);
      double d = rng.uniform(8, std::max(8.5, std::min(22.0, depth_room)));
      d = std::min(d, 2 * depth_room);
      double setback = rng.chance(0.7) ? 0.0 : rng.uniform(0.5, 4.0);
      Footprint f;
      switch (side) {
        case 0: f = {b.x0 + pos, b.y0 + setback, b.x0 + pos + w, b.y0 + setback + d}; break;
        case 1: f = {b.x1 - setback - d, b.y0 + pos, b.x1 - setback, b.y0 + pos + w}; break;
        case 2: f = {b.x1 - pos - w, b.y1 - setback - d, b.x1 - pos, b.y1 - setback}; break;
        default: f = {b.x0 + setback, b.y1 - pos - w, b.x0 + setback + d, b.y1 - pos}; break;
      }
      bool clear = w >= 5;
      for (const auto& o : placed) clear = clear && !f.overlaps(o, 0.05);
      if (!clear) {
        pos += 2;
        continue;
      }
      placed.push_back(f);
      if (city.single_facade) {
        const double height = rng.uniform(hmin, hmax);
        add_building(mesh, f, ch, height, kFacade0, kWhite, rng);
      } else {  // (the training cities: this exact expression, so their draws stay as they were)
        add_building(mesh, f, ch, rng.uniform(hmin, hmax), Material(kFacade0 + rng.range(0, kFacadeCount - 1)),
                     building_tint(rng), rng);
      }
      pos += w;
      if (rng.chance(0.25)) {
        double gap = std::min(rng.uniform(2, 8), std::max(0.0, len - pos));
        if (gap > 1 && rng.chance(0.6)) {
          Footprint wall;
          switch (side) {
            case 0: wall = {b.x0 + pos, b.y0, b.x0 + pos + gap, b.y0 + 0.3}; break;
            case 1: wall = {b.x1 - 0.3, b.y0 + pos, b.x1, b.y0 + pos + gap}; break;
            case 2: wall = {b.x1 - pos - gap, b.y1 - 0.3, b.x1 - pos, b.y1}; break;
            default: wall = {b.x0, b.y1 - pos - gap, b.x0 + 0.3, b.y1 - pos}; break;
          }
          bool wall_clear = true;
          for (const auto& o : placed) wall_clear = wall_clear && !wall.overlaps(o, 0.05);
          if (wall_clear) {
            placed.push_back(wall);
            add_wall(mesh, wall, ch, rng.uniform(1.5, 3.0), rng.chance(0.5) ? kWallBrick : kWallConcrete, kWhite);
          }
        }
        pos += gap;
      }
    }
  }
}

void park(const CityLayout& city, WorldMesh* mesh, const Footprint& b, Rng& rng) {
  const double ch = city.curb_height;
  const double area = (b.x1 - b.x0) * (b.y1 - b.y0);
  int n = int(area / rng.uniform(80, 250));
  for (int k = 0; k < n; ++k) {
    ObjectFrame f{{rng.uniform(b.x0 + 2, b.x1 - 2), rng.uniform(b.y0 + 2, b.y1 - 2), ch}, rng.uniform(0, 6.28)};
    add_tree(mesh, f, rng);
  }
  // Hedges or low walls along some sides, with an opening in the middle.
  for (int side = 0; side < 4; ++side) {
    if (!rng.chance(0.6)) continue;
    const Material m = rng.chance(0.6) ? kHedge : kWallBrick;
    const double h = m == kHedge ? rng.uniform(0.8, 1.5) : rng.uniform(0.6, 1.2);
    const double t = m == kHedge ? 0.8 : 0.3;
    const bool horizontal = side % 2 == 0;
    const double lo = horizontal ? b.x0 : b.y0, hi = horizontal ? b.x1 : b.y1;
    const double mid = 0.5 * (lo + hi);
    for (int half = 0; half < 2; ++half) {
      double a0 = half == 0 ? lo + 0.5 : mid + 2, a1 = half == 0 ? mid - 2 : hi - 0.5;
      if (a1 - a0 < 2) continue;
      Footprint f = horizontal ? (side == 0 ? Footprint{a0, b.y0 + 0.3, a1, b.y0 + 0.3 + t}
                                            : Footprint{a0, b.y1 - 0.3 - t, a1, b.y1 - 0.3})
                               : (side == 1 ? Footprint{b.x1 - 0.3 - t, a0, b.x1 - 0.3, a1}
                                            : Footprint{b.x0 + 0.3, a0, b.x0 + 0.3 + t, a1});
      add_wall(mesh, f, ch, h, m, m == kHedge ? shade(kWhite, rng.uniform(0.85, 1.1)) : kWhite);
    }
  }
}

void parking_lot(const CityLayout& city, WorldMesh* mesh, const Footprint& b, Rng& rng) {
  const double ch = city.curb_height;
  // Rows of cars facing +-y, 2.6 m apart, with a 6 m aisle between row pairs.
  for (double y = b.y0 + 3.5; y + 3 < b.y1; y += 11.5)
    for (int row = 0; row < 2; ++row) {
      double cy = y + row * 5.2;
      if (cy + 2.5 > b.y1) break;
      for (double x = b.x0 + 2; x + 2 < b.x1; x += 2.7)
        if (rng.chance(0.65))
          add_car(mesh, {{x, cy, ch}, row == 0 ? M_PI / 2 : -M_PI / 2}, city.split, rng);
    }
  for (int side = 0; side < 4; ++side) {
    if (!rng.chance(0.5)) continue;
    Material m = rng.chance(0.5) ? kWallConcrete : kWallBrick;
    double h = rng.uniform(1.8, 3.2);
    Footprint f = side == 0 ? Footprint{b.x0, b.y0 - 0.3, b.x1 - 8, b.y0}
                : side == 1 ? Footprint{b.x1, b.y0, b.x1 + 0.3, b.y1 - 8}
                : side == 2 ? Footprint{b.x0 + 8, b.y1, b.x1, b.y1 + 0.3}
                            : Footprint{b.x0 - 0.3, b.y0 + 8, b.x0, b.y1};
    add_wall(mesh, f, ch, h, m, kWhite);
  }
}

}  // namespace

void build_blocks(const CityLayout& city, int i0, int i1, int j0, int j1, WorldMesh* mesh) {
  const double inset = city.half_width() + city.sidewalk_width;
  for (int i = i0; i < i1; ++i)
    for (int j = j0; j < j1; ++j) {
      Rng rng(hash_ints(city.seed, 0xb10cu, uint64_t(int64_t(city.cell(i))), uint64_t(int64_t(city.cell(j)))));
      Footprint b{city.x(i) + inset, city.y(j) + inset, city.x(i + 1) - inset, city.y(j + 1) - inset};
      if (b.x1 - b.x0 < 10 || b.y1 - b.y0 < 10) continue;
      double u = rng.uniform();
      if (u < 0.64) {
        ground(mesh, b, city.curb_height, kGrass, 8.0);
        building_row(city, mesh, b, rng);
      } else if (u < 0.82) {
        ground(mesh, b, city.curb_height, kGrass, 8.0);
        park(city, mesh, b, rng);
      } else {
        Footprint lot{b.x0 + 0.3, b.y0 + 0.3, b.x1 - 0.3, b.y1 - 0.3};
        ground(mesh, b, city.curb_height, kGravel, 8.0);
        parking_lot(city, mesh, lot, rng);
      }
    }
}

void build_city(const CityLayout& city, int i0, int i1, int j0, int j1, WorldMesh* mesh) {
  // Open ground around and under everything, far enough that the horizon is ground, not void.
  const double m = 600;
  ground(mesh, {city.x(i0) - m, city.y(j0) - m, city.x(i1) + m, city.y(j1) + m}, -0.05, kGrass, 60.0);
  build_streets(city, i0, i1, j0, j1, mesh);
  build_blocks(city, i0, i1, j0, j1, mesh);
}

}  // namespace ffvo::synth
