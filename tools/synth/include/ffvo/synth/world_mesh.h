// Collects the triangles of a synthetic world, bucketed by (chunk, material) so the renderer
// can draw only the chunks in view with one texture bind each. Geometry is emitted either
// "warped" (in lattice space, every vertex sent through the city's smooth warp, so straight
// lattice streets become curves) or "rigid" (an object frame whose origin is warped, so cars
// and poles keep their shape).
#pragma once
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

#include <Eigen/Core>

#include "ffvo/synth/textures.h"
#include "ffvo/viewer/mesh_renderer.h"

namespace ffvo::synth {

// x' = x + a1 sin(k1 y + p1), y' = y + a2 sin(k2 x + p2): streets along x bend in y and
// streets along y bend in x. With a*k < 0.5 the map stays one-to-one and gentle.
struct Warp {
  double a1 = 0, k1 = 0, p1 = 0, a2 = 0, k2 = 0, p2 = 0;
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
  Eigen::Matrix2d jacobian(const Eigen::Vector2d& p) const;
};

struct Rgba { uint8_t r = 255, g = 255, b = 255, a = 255; };
Rgba shade(Rgba c, double s);  // brightness scale, clamped

struct Chunk {
  Material material;
  bool detail = false;  // small rigid objects, which the renderer skips when far away
  std::vector<gl::MeshVertex> vertices;
  std::vector<uint32_t> indices;
  Eigen::Vector3d lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
};

// A rigid object frame in lattice space: origin and heading (radians from lattice +x).
struct ObjectFrame {
  Eigen::Vector3d origin;
  double heading = 0;
};

class WorldMesh {
 public:
  WorldMesh(const Warp& warp, const TextureSet& textures, double chunk_metres = 48.0);

  // A planar quad a-b-c-d (lattice space), texture coordinates in metres (divided by the
  // material's tile size here), split into pieces of at most `max_piece` metres so the warp
  // bends it smoothly. Tints per corner.
  void warped_quad(Material m, const Eigen::Vector3d p[4], const Eigen::Vector2d uv_m[4],
                   const Rgba tint[4], double max_piece = 4.0);
  // Same, but the corners are in the object frame and the quad is moved rigidly.
  void rigid_quad(Material m, const ObjectFrame& f, const Eigen::Vector3d p[4],
                  const Eigen::Vector2d uv_m[4], Rgba tint);
  // An axis-aligned box in the object frame [lo, hi]; faces textured in metres. `top` and
  // `bottom` say whether to emit those faces.
  void rigid_box(Material m, const ObjectFrame& f, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, Rgba tint, bool top = true, bool bottom = false);
  // A vertical n-sided prism (trunks, poles) centred at the frame origin.
  void rigid_prism(Material m, const ObjectFrame& f, double radius, double z0, double z1, int sides,
                   Rgba tint);
  // A lumpy ellipsoid (tree crowns), jitter from `seed`.
  void rigid_blob(Material m, const ObjectFrame& f, const Eigen::Vector3d& centre,
                  const Eigen::Vector3d& radii, uint64_t seed, Rgba tint);

  Eigen::Vector3d to_world(const Eigen::Vector3d& lattice) const;
  const TextureSet& textures() const { return textures_; }
  const std::map<std::tuple<int, int, int, int>, Chunk>& chunks() const { return chunks_; }
  size_t triangle_count() const { return triangles_; }

 private:
  void triangle_pair(Material m, const Eigen::Vector3d w[4], const Eigen::Vector2d uv[4],
                     const Rgba tint[4], bool detail);
  Eigen::Vector3d rigid_to_world(const ObjectFrame& f, const Eigen::Vector3d& local) const;

  Warp warp_;
  const TextureSet& textures_;
  double chunk_;
  std::map<std::tuple<int, int, int, int>, Chunk> chunks_;
  size_t triangles_ = 0;
};

}  // namespace ffvo::synth
