#include "ffvo/synth/props.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ffvo::synth {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Vertical faces of a footprint box (counter-clockwise), texture u along the face from its
// start, v = height above base. The bottom `band` metres darken towards the ground (a cheap
// stand-in for ambient occlusion, which gives walls a visible foot).
void warped_walls(WorldMesh* mesh, const Footprint& f, double z0, double z1, Material m, Rgba tint,
                  double v0 = 0.0) {
  const Vector2d c[4] = {{f.x0, f.y0}, {f.x1, f.y0}, {f.x1, f.y1}, {f.x0, f.y1}};
  const double band = std::min(1.2, 0.5 * (z1 - z0));
  for (int k = 0; k < 4; ++k) {
    Vector2d a = c[k], b = c[(k + 1) % 4];
    double len = (b - a).norm();
    auto quad = [&](double za, double zb, Rgba ta, Rgba tb) {
      const Vector3d p[4] = {{a.x(), a.y(), za}, {b.x(), b.y(), za}, {b.x(), b.y(), zb}, {a.x(), a.y(), zb}};
      const Vector2d uv[4] = {{0, v0 + za - z0}, {len, v0 + za - z0}, {len, v0 + zb - z0}, {0, v0 + zb - z0}};
      const Rgba t[4] = {ta, ta, tb, tb};
      mesh->warped_quad(m, p, uv, t, 4.0);
    };
    if (v0 == 0.0) {
      quad(z0, z0 + band, shade(tint, 0.7), shade(tint, 0.95));
      quad(z0 + band, z1, shade(tint, 0.95), tint);
    } else {
      quad(z0, z1, tint, tint);
    }
  }
}

void warped_top(WorldMesh* mesh, const Footprint& f, double z, Material m, Rgba tint) {
  const Vector3d p[4] = {{f.x0, f.y0, z}, {f.x1, f.y0, z}, {f.x1, f.y1, z}, {f.x0, f.y1, z}};
  const Vector2d uv[4] = {{f.x0, f.y0}, {f.x1, f.y0}, {f.x1, f.y1}, {f.x0, f.y1}};
  const Rgba t[4] = {tint, tint, tint, tint};
  mesh->warped_quad(m, p, uv, t, 6.0);
}

Rgba rgba(double r, double g, double b) {
  auto q = [](double v) { return uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  return {q(r), q(g), q(b), 255};
}

}  // namespace

void add_building(WorldMesh* mesh, const Footprint& f, double base_z, double height, Material facade,
                  Rgba tint, Rng& rng) {
  // Whole floors, so the window rows end at the roof line.
  const double floor_h = mesh->textures().tile[facade].v / 4.0;
  const int floors = std::max(1, int(std::lround(height / floor_h)));
  const double top = base_z + floors * floor_h + rng.uniform(0.3, 0.8);  // parapet above the top floor
  warped_walls(mesh, f, base_z, top, facade, tint);
  warped_top(mesh, f, top, kRoof, {255, 255, 255, 255});
  const double w = f.x1 - f.x0, d = f.y1 - f.y0;
  if (floors >= 6 && w > 14 && d > 14 && rng.chance(0.4)) {
    // A set-back upper part.
    Footprint u{f.x0 + 3, f.y0 + 3, f.x1 - 3, f.y1 - 3};
    int extra = rng.range(2, 6);
    double top2 = top + extra * floor_h;
    warped_walls(mesh, u, top, top2, facade, shade(tint, 0.95), top - base_z);
    warped_top(mesh, u, top2, kRoof, {255, 255, 255, 255});
  } else if (floors >= 3 && w > 8 && d > 8 && rng.chance(0.5)) {
    // Roof plant room.
    double bw = rng.uniform(2, std::min(6.0, w / 2)), bd = rng.uniform(2, std::min(6.0, d / 2));
    double cx = rng.uniform(f.x0 + bw, f.x1 - bw), cy = rng.uniform(f.y0 + bd, f.y1 - bd);
    Footprint b{cx - bw / 2, cy - bd / 2, cx + bw / 2, cy + bd / 2};
    double bh = rng.uniform(1.5, 3.0);
    warped_walls(mesh, b, top, top + bh, kWallConcrete, {220, 220, 220, 255}, 1.0);
    warped_top(mesh, b, top + bh, kRoof, {200, 200, 200, 255});
  }
}

void add_wall(WorldMesh* mesh, const Footprint& f, double base_z, double height, Material m, Rgba tint) {
  warped_walls(mesh, f, base_z, base_z + height, m, tint);
  warped_top(mesh, f, base_z + height, m, shade(tint, 0.9));
}

void add_car(WorldMesh* mesh, const ObjectFrame& fr, Split split, Rng& rng) {
  static const double train[][3] = {{0.92, 0.92, 0.92}, {0.7, 0.72, 0.74}, {0.08, 0.08, 0.09},
                                    {0.12, 0.2, 0.45}, {0.6, 0.08, 0.08}, {0.4, 0.42, 0.44}};
  static const double test[][3] = {{0.15, 0.4, 0.2}, {0.85, 0.75, 0.15}, {0.85, 0.4, 0.1},
                                   {0.78, 0.72, 0.6}, {0.1, 0.45, 0.5}, {0.35, 0.22, 0.12}};
  const double* c = split == Split::kTrain ? train[rng.range(0, 5)] : test[rng.range(0, 5)];
  Rgba paint = shade(rgba(c[0], c[1], c[2]), rng.uniform(0.9, 1.1));
  const bool van = rng.chance(0.15);
  const double L = van ? rng.uniform(4.8, 5.6) : rng.uniform(3.8, 4.8);
  const double W = van ? rng.uniform(1.9, 2.1) : rng.uniform(1.7, 1.9);
  const double body_top = van ? 1.1 : 0.95;
  const double cabin_top = van ? 2.1 : rng.uniform(1.4, 1.5);
  // One box per axle reads as a pair of wheels from any side and costs half the triangles.
  for (int sx = -1; sx <= 1; sx += 2) {
    double x = sx * (L / 2 - 0.75);
    mesh->rigid_box(kTire, fr, {x - 0.32, -W / 2 + 0.02, 0.0}, {x + 0.32, W / 2 - 0.02, 0.62}, {255, 255, 255, 255});
  }
  mesh->rigid_box(kCarPaint, fr, {-L / 2, -W / 2, 0.3}, {L / 2, W / 2, body_top}, paint);
  const double cx0 = van ? -L / 2 + 0.1 : -L / 2 + 0.8, cx1 = van ? L / 2 - 0.9 : L / 2 - 1.3;
  mesh->rigid_box(kCarGlass, fr, {cx0, -W / 2 + 0.1, body_top}, {cx1, W / 2 - 0.1, cabin_top},
                  {255, 255, 255, 255}, false);
  mesh->rigid_box(kCarPaint, fr, {cx0 - 0.02, -W / 2 + 0.08, cabin_top}, {cx1 + 0.02, W / 2 - 0.08, cabin_top + 0.06},
                  paint);
}

void add_tree(WorldMesh* mesh, const ObjectFrame& fr, Rng& rng) {
  const double trunk_h = rng.uniform(1.8, 3.2), r = rng.uniform(0.12, 0.25);
  mesh->rigid_prism(kBark, fr, r, 0.0, trunk_h + 0.5, 6, {255, 255, 255, 255});
  Rgba leaf = rgba(rng.uniform(0.75, 1.0), rng.uniform(0.8, 1.0), rng.uniform(0.65, 0.95));
  double rx = rng.uniform(1.4, 3.0), rz = rx * rng.uniform(0.8, 1.3);
  mesh->rigid_blob(kFoliage, fr, {0, 0, trunk_h + rz * 0.8}, {rx, rx * rng.uniform(0.85, 1.15), rz},
                   rng.next(), leaf);
  if (rng.chance(0.4)) {
    double r2 = rx * 0.7;
    mesh->rigid_blob(kFoliage, fr, {rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), trunk_h + rz * 1.5},
                     {r2, r2, r2}, rng.next(), shade(leaf, 1.08));
  }
}

void add_lamp(WorldMesh* mesh, const ObjectFrame& fr, Rng& rng) {
  const double h = rng.uniform(6.0, 8.0), arm = rng.uniform(1.2, 2.2);
  const Rgba grey{200, 200, 200, 255};
  mesh->rigid_prism(kMetal, fr, 0.09, 0.0, h, 6, grey);
  mesh->rigid_box(kMetal, fr, {-0.05, 0.0, h - 0.25}, {0.05, arm, h - 0.15}, grey);
  mesh->rigid_box(kMetal, fr, {-0.18, arm - 0.2, h - 0.35}, {0.18, arm + 0.45, h - 0.15}, {235, 235, 230, 255});
}

void add_traffic_light(WorldMesh* mesh, const ObjectFrame& fr) {
  const Rgba dark{60, 60, 60, 255};
  mesh->rigid_prism(kMetal, fr, 0.1, 0.0, 3.4, 6, {120, 120, 120, 255});
  mesh->rigid_box(kTire, fr, {-0.18, -0.15, 3.4}, {0.18, 0.15, 4.4}, dark);
  const Rgba lights[3] = {{230, 40, 30, 255}, {240, 190, 40, 255}, {40, 200, 80, 255}};
  for (int k = 0; k < 3; ++k) {
    double z = 4.2 - 0.3 * k;
    for (int side = -1; side <= 1; side += 2) {
      const double x = side * 0.185;
      const Vector3d p[4] = {{x, -0.08, z - 0.08}, {x, 0.08, z - 0.08}, {x, 0.08, z + 0.08}, {x, -0.08, z + 0.08}};
      const Vector2d uv[4] = {{0, 0}, {0.16, 0}, {0.16, 0.16}, {0, 0.16}};
      mesh->rigid_quad(kPaint, fr, p, uv, lights[k]);
    }
  }
}

void add_sign(WorldMesh* mesh, const ObjectFrame& fr, Rng& rng) {
  static const Rgba colours[4] = {{30, 70, 170, 255}, {200, 30, 30, 255}, {240, 240, 240, 255}, {240, 200, 30, 255}};
  mesh->rigid_prism(kMetal, fr, 0.04, 0.0, 2.9, 5, {190, 190, 190, 255});
  double s = rng.uniform(0.5, 0.8);
  mesh->rigid_box(kPaint, fr, {-0.03, -s / 2, 2.3}, {0.03, s / 2, 2.3 + s}, colours[rng.range(0, 3)]);
}

}  // namespace ffvo::synth
