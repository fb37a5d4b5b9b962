// Streets of the city lattice: asphalt, lane markings, crossings, curbs, sidewalks and what
// stands on them (lamps, trees, signs, parked cars, traffic lights).
#include <algorithm>
#include <cmath>

#include "ffvo/synth/city.h"
#include "ffvo/synth/props.h"

namespace ffvo::synth {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

const Rgba kWhite{255, 255, 255, 255};
const Rgba kLineWhite{240, 240, 236, 255};
const Rgba kLineYellow{235, 190, 60, 255};

// One street between two lattice nodes in its own coordinates: `a` along it, `c` across it
// (positive = left of the direction of increasing a).
struct StreetFrame {
  bool along_x;
  double centre;  // y of an x-street, x of a y-street
  Vector3d lattice(double a, double c, double z) const {
    return along_x ? Vector3d(a, centre + c, z) : Vector3d(centre - c, a, z);
  }
  double heading() const { return along_x ? 0.0 : M_PI / 2; }
};

void flat(WorldMesh* mesh, const StreetFrame& s, Material m, double a0, double a1, double c0, double c1,
          double z, Rgba tint, bool world_uv) {
  const Vector3d p[4] = {s.lattice(a0, c0, z), s.lattice(a1, c0, z), s.lattice(a1, c1, z), s.lattice(a0, c1, z)};
  // Ground surfaces take lattice coordinates (continuous across pieces); markings u across, v along.
  Vector2d uv[4];
  if (world_uv) {
    for (int k = 0; k < 4; ++k) uv[k] = p[k].head<2>();
  } else {
    uv[0] = {c0, a0}; uv[1] = {c0, a1}; uv[2] = {c1, a1}; uv[3] = {c1, a0};
  }
  const Rgba t[4] = {tint, tint, tint, tint};
  mesh->warped_quad(m, p, uv, t, 4.0);
}

void curb_face(WorldMesh* mesh, const StreetFrame& s, double a0, double a1, double c, double h) {
  const Vector3d p[4] = {s.lattice(a0, c, 0), s.lattice(a1, c, 0), s.lattice(a1, c, h), s.lattice(a0, c, h)};
  const Vector2d uv[4] = {{a0, 0}, {a1, 0}, {a1, h}, {a0, h}};
  const Rgba t[4] = {shade(kWhite, 0.8), shade(kWhite, 0.8), kWhite, kWhite};
  mesh->warped_quad(kCurb, p, uv, t, 4.0);
}

void line(WorldMesh* mesh, const StreetFrame& s, double a0, double a1, double c, double width, Rgba col,
          double dash, double gap) {
  const double z = 0.015;
  if (dash <= 0) {
    flat(mesh, s, kPaint, a0, a1, c - width / 2, c + width / 2, z, col, false);
    return;
  }
  // Dashes on a global phase, so they line up across pieces.
  double period = dash + gap;
  for (double a = std::ceil(a0 / period) * period; a + dash <= a1; a += period)
    flat(mesh, s, kPaint, a, a + dash, c - width / 2, c + width / 2, z, col, false);
}

void crossing(WorldMesh* mesh, const StreetFrame& s, double a_lo, double a_hi, double hw) {
  for (double c = -hw + 0.6; c + 0.5 <= hw - 0.5; c += 1.1)
    flat(mesh, s, kPaint, a_lo, a_hi, c, c + 0.5, 0.015, kLineWhite, false);
}

ObjectFrame frame_at(const StreetFrame& s, double a, double c, double z, double heading_offset) {
  return {s.lattice(a, c, z), s.heading() + heading_offset};
}

void street(const CityLayout& city, WorldMesh* mesh, const StreetFrame& s, double a0, double a1,
            double sa0, double sa1, Rng& rng) {
  const double hw = city.half_width(), sw = city.sidewalk_width, ch = city.curb_height;
  const double drive = city.lanes * city.lane_width;
  flat(mesh, s, kAsphalt, a0, a1, -hw, hw, 0.0, kWhite, true);
  // Markings.
  const double m0 = a0 + 0.5, m1 = a1 - 0.5;
  if (city.lanes == 1) {
    int style = rng.range(0, 2);
    if (style == 0) line(mesh, s, m0, m1, 0.0, 0.12, kLineWhite, 3.0, 5.0);
    if (style == 1) line(mesh, s, m0, m1, 0.0, 0.12, kLineYellow, 3.0, 4.0);
    if (style == 2) {
      line(mesh, s, m0, m1, -0.1, 0.1, kLineYellow, 0, 0);
      line(mesh, s, m0, m1, 0.1, 0.1, kLineYellow, 0, 0);
    }
  } else {
    line(mesh, s, m0, m1, -0.1, 0.1, kLineYellow, 0, 0);
    line(mesh, s, m0, m1, 0.1, 0.1, kLineYellow, 0, 0);
    for (int side = -1; side <= 1; side += 2)
      line(mesh, s, m0, m1, side * city.lane_width, 0.12, kLineWhite, 3.0, 6.0);
  }
  const double edge = city.parking_width > 0 ? drive + 0.06 : hw - 0.35;
  for (int side = -1; side <= 1; side += 2) line(mesh, s, m0, m1, side * edge, 0.12, kLineWhite, 0, 0);
  if (a1 - a0 > 30) {
    for (int end = 0; end < 2; ++end) {
      if (!rng.chance(0.55)) continue;
      if (end == 0) {
        crossing(mesh, s, a0 + 1.0, a0 + 4.0, hw);
        flat(mesh, s, kPaint, a0 + 4.8, a0 + 5.2, 0.15, drive, 0.015, kLineWhite, false);  // stop line
      } else {
        crossing(mesh, s, a1 - 4.0, a1 - 1.0, hw);
        flat(mesh, s, kPaint, a1 - 5.2, a1 - 4.8, -drive, -0.15, 0.015, kLineWhite, false);
      }
    }
  }
  // Curbs and sidewalks.
  for (int side = -1; side <= 1; side += 2) {
    curb_face(mesh, s, a0, a1, side * hw, ch);
    double c0 = side > 0 ? hw : -hw - sw, c1 = side > 0 ? hw + sw : -hw;
    flat(mesh, s, kSidewalk, sa0, sa1, c0, c1, ch, kWhite, true);
  }
  // Street furniture, per side. Side +1 is left of +a; a lamp arm points at the road.
  const bool trees = rng.chance(0.55);
  for (int side = -1; side <= 1; side += 2) {
    const double lamp_gap = rng.uniform(22, 40);
    std::vector<double> lamps;
    for (double a = sa0 + rng.uniform(2, lamp_gap); a < sa1 - 2; a += lamp_gap) {
      lamps.push_back(a);
      add_lamp(mesh, frame_at(s, a, side * (hw + 0.45), ch, side > 0 ? M_PI : 0.0), rng);
    }
    if (trees && sw >= 2.8) {
      double spacing = rng.uniform(6, 12);
      for (double a = sa0 + rng.uniform(2, spacing); a < sa1 - 2.5; a += spacing * rng.uniform(0.8, 1.2)) {
        bool clear = true;
        for (double l : lamps) clear = clear && std::fabs(l - a) > 3.0;
        if (clear) add_tree(mesh, frame_at(s, a, side * (hw + std::min(1.4, sw / 2)), ch, 0.0), rng);
      }
    }
    if (rng.chance(0.3))
      add_sign(mesh, frame_at(s, rng.uniform(sa0 + 3, std::max(sa0 + 4, sa1 - 3)), side * (hw + 0.35), ch, 0.0), rng);
    if (city.parking_width > 0) {
      const double c = side * (drive + city.parking_width / 2);
      for (double a = a0 + 6; a < a1 - 11;) {
        double len = 4.6;
        if (rng.chance(0.7))
          add_car(mesh, frame_at(s, a + len / 2, c, 0.0, side > 0 ? M_PI : 0.0), city.split, rng);
        a += len + rng.uniform(0.6, 4.0);
      }
    }
  }
}

}  // namespace

void build_streets(const CityLayout& city, int i0, int i1, int j0, int j1, WorldMesh* mesh) {
  const double hw = city.half_width(), sw = city.sidewalk_width, ch = city.curb_height;
  for (int i = i0; i <= i1; ++i)
    for (int j = j0; j <= j1; ++j) {
      Rng rng(hash_ints(city.seed, 0x1e75u, uint64_t(int64_t(city.cell(i))), uint64_t(int64_t(city.cell(j)))));
      StreetFrame s{true, city.y(j)};
      const double x = city.x(i);
      flat(mesh, s, kAsphalt, x - hw, x + hw, -hw, hw, 0.0, kWhite, true);  // the intersection
      if (rng.chance(0.5))  // lights on two opposite corners
        for (int corner = -1; corner <= 1; corner += 2)
          add_traffic_light(mesh, {Vector3d(x + corner * (hw + 0.5), city.y(j) + corner * (hw + 0.5), ch), 0.0});
      if (i < i1) {
        Rng r(hash_ints(city.seed, 0x57u, uint64_t(int64_t(city.cell(i))), uint64_t(int64_t(city.cell(j)))));
        const double a0 = x + hw, a1 = city.x(i + 1) - hw;
        street(city, mesh, s, a0, a1, a0, a1, r);
      }
      if (j < j1) {
        Rng r(hash_ints(city.seed, 0x58u, uint64_t(int64_t(city.cell(i))), uint64_t(int64_t(city.cell(j)))));
        StreetFrame sy{false, x};
        const double a0 = city.y(j) + hw, a1 = city.y(j + 1) - hw;
        // y-street sidewalks stop where the x-street sidewalks (which own the corners) begin.
        street(city, mesh, sy, a0, a1, a0 + sw, a1 - sw, r);
      }
    }
}

}  // namespace ffvo::synth
