#include "ffvo/synth/world_mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "ffvo/synth/rng.h"

namespace ffvo::synth {

using Eigen::Vector2d;
using Eigen::Vector3d;

Vector2d Warp::apply(const Vector2d& p) const {
  return {p.x() + a1 * std::sin(k1 * p.y() + p1), p.y() + a2 * std::sin(k2 * p.x() + p2)};
}

Eigen::Matrix2d Warp::jacobian(const Vector2d& p) const {
  Eigen::Matrix2d J;
  J << 1.0, a1 * k1 * std::cos(k1 * p.y() + p1), a2 * k2 * std::cos(k2 * p.x() + p2), 1.0;
  return J;
}

Rgba shade(Rgba c, double s) {
  auto q = [s](uint8_t v) { return uint8_t(std::clamp(std::lround(v * s), 0L, 255L)); };
  return {q(c.r), q(c.g), q(c.b), c.a};
}

WorldMesh::WorldMesh(const Warp& warp, const TextureSet& textures, double chunk_metres)
    : warp_(warp), textures_(textures), chunk_(chunk_metres) {}

Vector3d WorldMesh::to_world(const Vector3d& p) const {
  Vector2d q = warp_.apply(p.head<2>());
  return {q.x(), q.y(), p.z()};
}

Vector3d WorldMesh::rigid_to_world(const ObjectFrame& f, const Vector3d& local) const {
  Vector2d dir = warp_.jacobian(f.origin.head<2>()) * Vector2d(std::cos(f.heading), std::sin(f.heading));
  dir.normalize();
  Vector2d side(-dir.y(), dir.x());
  Vector3d o = to_world(f.origin);
  Vector2d xy = o.head<2>() + dir * local.x() + side * local.y();
  return {xy.x(), xy.y(), o.z() + local.z()};
}

void WorldMesh::triangle_pair(Material m, const Vector3d w[4], const Vector2d uv[4],
                              const Rgba tint[4], bool detail) {
  Vector3d n = (w[1] - w[0]).cross(w[3] - w[0]);
  if (n.norm() < 1e-12) n = (w[2] - w[1]).cross(w[3] - w[1]);
  if (n.norm() < 1e-12) return;  // degenerate
  n.normalize();
  Vector3d c = 0.25 * (w[0] + w[1] + w[2] + w[3]);
  auto key = std::make_tuple(int(std::floor(c.x() / chunk_)), int(std::floor(c.y() / chunk_)), int(m), int(detail));
  Chunk& ch = chunks_[key];
  ch.material = m;
  ch.detail = detail;
  uint32_t base = uint32_t(ch.vertices.size());
  const TileSize& tile = textures_.tile[m];
  for (int k = 0; k < 4; ++k) {
    gl::MeshVertex v;
    for (int d = 0; d < 3; ++d) {
      v.position[d] = float(w[k][d]);
      v.normal[d] = float(n[d]);
    }
    v.uv[0] = float(uv[k].x() / tile.u);
    v.uv[1] = float(uv[k].y() / tile.v);
    v.tint[0] = tint[k].r;
    v.tint[1] = tint[k].g;
    v.tint[2] = tint[k].b;
    v.tint[3] = tint[k].a;
    ch.vertices.push_back(v);
    ch.lo = ch.lo.cwiseMin(w[k]);
    ch.hi = ch.hi.cwiseMax(w[k]);
  }
  for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) ch.indices.push_back(base + i);
  triangles_ += 2;
}

void WorldMesh::warped_quad(Material m, const Vector3d p[4], const Vector2d uv[4],
                            const Rgba tint[4], double max_piece) {
  int nu = std::max(1, int(std::ceil(std::max((p[1] - p[0]).head<2>().norm(),
                                              (p[2] - p[3]).head<2>().norm()) / max_piece)));
  int nv = std::max(1, int(std::ceil(std::max((p[3] - p[0]).head<2>().norm(),
                                              (p[2] - p[1]).head<2>().norm()) / max_piece)));
  auto lerp_tint = [](Rgba a, Rgba b, double t) {
    auto l = [t](uint8_t x, uint8_t y) { return uint8_t(std::lround(x + (y - x) * t)); };
    return Rgba{l(a.r, b.r), l(a.g, b.g), l(a.b, b.b), l(a.a, b.a)};
  };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      Vector3d w[4];
      Vector2d t[4];
      Rgba c[4];
      const double us[4] = {double(i) / nu, double(i + 1) / nu, double(i + 1) / nu, double(i) / nu};
      const double vs[4] = {double(j) / nv, double(j) / nv, double(j + 1) / nv, double(j + 1) / nv};
      for (int k = 0; k < 4; ++k) {
        double u = us[k], v = vs[k];
        Vector3d q = (1 - u) * (1 - v) * p[0] + u * (1 - v) * p[1] + u * v * p[2] + (1 - u) * v * p[3];
        w[k] = to_world(q);
        t[k] = (1 - u) * (1 - v) * uv[0] + u * (1 - v) * uv[1] + u * v * uv[2] + (1 - u) * v * uv[3];
        c[k] = lerp_tint(lerp_tint(tint[0], tint[1], u), lerp_tint(tint[3], tint[2], u), v);
      }
      triangle_pair(m, w, t, c, false);
    }
}

void WorldMesh::rigid_quad(Material m, const ObjectFrame& f, const Vector3d p[4],
                           const Vector2d uv[4], Rgba tint) {
  Vector3d w[4];
  for (int k = 0; k < 4; ++k) w[k] = rigid_to_world(f, p[k]);
  const Rgba c[4] = {tint, tint, tint, tint};
  triangle_pair(m, w, uv, c, true);
}

void WorldMesh::rigid_box(Material m, const ObjectFrame& f, const Vector3d& lo, const Vector3d& hi,
                          Rgba tint, bool top, bool bottom) {
  const double x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  const double dx = x1 - x0, dy = y1 - y0, dz = z1 - z0;
  auto face = [&](Vector3d a, Vector3d b, Vector3d c, Vector3d d, double su, double sv) {
    const Vector3d p[4] = {a, b, c, d};
    const Vector2d uv[4] = {{0, 0}, {su, 0}, {su, sv}, {0, sv}};
    rigid_quad(m, f, p, uv, tint);
  };
  face({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, dx, dz);
  face({x1, y1, z0}, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, dx, dz);
  face({x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}, dy, dz);
  face({x0, y1, z0}, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, dy, dz);
  if (top) face({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, dx, dy);
  if (bottom) face({x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}, dy, dx);
}

void WorldMesh::rigid_prism(Material m, const ObjectFrame& f, double r, double z0, double z1,
                            int sides, Rgba tint) {
  for (int s = 0; s < sides; ++s) {
    double a0 = 2 * M_PI * s / sides, a1 = 2 * M_PI * (s + 1) / sides;
    const Vector3d p[4] = {{r * std::cos(a0), r * std::sin(a0), z0},
                           {r * std::cos(a1), r * std::sin(a1), z0},
                           {r * std::cos(a1), r * std::sin(a1), z1},
                           {r * std::cos(a0), r * std::sin(a0), z1}};
    double arc = 2 * M_PI * r / sides;
    const Vector2d uv[4] = {{arc * s, z0}, {arc * (s + 1), z0}, {arc * (s + 1), z1}, {arc * s, z1}};
    rigid_quad(m, f, p, uv, tint);
  }
}

void WorldMesh::rigid_blob(Material m, const ObjectFrame& f, const Vector3d& centre,
                           const Vector3d& radii, uint64_t seed, Rgba tint) {
  // A latitude-longitude sphere, 4 x 6 quads, radius jittered per vertex for a lumpy crown.
  const int nlat = 4, nlon = 6;
  Vector3d grid[nlat + 1][nlon + 1];
  for (int i = 0; i <= nlat; ++i)
    for (int j = 0; j <= nlon; ++j) {
      double th = M_PI * i / nlat, ph = 2 * M_PI * (j % nlon) / nlon;
      double jit = (i == 0 || i == nlat)
                       ? 1.0
                       : 0.8 + 0.4 * double(hash_ints(seed, uint64_t(i), uint64_t(j % nlon)) >> 11) /
                                   9007199254740992.0;
      grid[i][j] = centre + Vector3d(radii.x() * std::sin(th) * std::cos(ph) * jit,
                                     radii.y() * std::sin(th) * std::sin(ph) * jit,
                                     -radii.z() * std::cos(th) * jit);
    }
  for (int i = 0; i < nlat; ++i)
    for (int j = 0; j < nlon; ++j) {
      const Vector3d p[4] = {grid[i][j], grid[i][j + 1], grid[i + 1][j + 1], grid[i + 1][j]};
      const double cu = 2 * M_PI * std::max(radii.x(), radii.y()) / nlon, cv = M_PI * radii.z() / nlat;
      const Vector2d uv[4] = {{cu * j, cv * i}, {cu * (j + 1), cv * i}, {cu * (j + 1), cv * (i + 1)},
                              {cu * j, cv * (i + 1)}};
      rigid_quad(m, f, p, uv, shade(tint, 0.85 + 0.3 * double(i) / nlat));
    }
}

}  // namespace ffvo::synth
