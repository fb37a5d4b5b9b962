// Renders frames of a built world: uploads its chunks to a gl::MeshRenderer, culls chunks
// outside the view, renders supersampled (factor x factor samples per pixel, box-filtered for
// colour) and returns colour plus exact metric depth. Depth is the view z of the centre sample
// of each pixel's block, which for odd factors lies exactly on the pixel centre, so depth is
// never an average across an edge.
#pragma once
#include <cstdint>
#include <vector>

#include "ffvo/synth/camera.h"
#include "ffvo/synth/textures.h"
#include "ffvo/synth/world_mesh.h"
#include "ffvo/viewer/mesh_renderer.h"

namespace ffvo::synth {

struct Atmosphere {
  Eigen::Vector3d sun{0.4, 0.3, 0.8};  // towards the sun, unit
  float ambient = 0.45f, diffuse = 0.6f;
  float zenith[3] = {0.25f, 0.45f, 0.8f}, horizon[3] = {0.75f, 0.8f, 0.85f};
  float fog_density = 0.004f, cloud_cover = 0.4f, cloud_offset[2] = {0, 0};
};

Atmosphere make_atmosphere(uint64_t seed, Split split);

struct FrameImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width*height*3, top row first
  std::vector<float> z;      // metres along the optical axis; 0 where nothing was hit (sky)
};

class SceneRenderer {
 public:
  // supersample must be odd (1, 3, 5). The GL context of `gl` must be current.
  SceneRenderer(const gl::Functions& gl, const Intrinsics& k, int supersample, const WorldMesh& world,
                const TextureSet& textures, const Atmosphere& atmosphere);
  void render(const Pose& pose, FrameImage* out);
  size_t chunks_drawn() const { return drawn_; }

 private:
  struct ChunkRef { int mesh; int material; bool detail; Eigen::Vector3d lo, hi; };
  bool visible(const ChunkRef& c, const Pose& pose) const;

  Intrinsics k_, kss_;
  int ss_;
  gl::MeshRenderer renderer_;
  Atmosphere atm_;
  std::vector<ChunkRef> chunks_;
  std::vector<uint8_t> rgba_;
  std::vector<float> z_;
  size_t drawn_ = 0;
  static constexpr double kNear = 0.5, kFar = 1500.0;
  // Small objects (cars, trees, poles) farther than this are a pixel or two wide and mostly
  // fog; skipping them halves the triangles drawn.
  static constexpr double kDetailRange = 180.0;
};

}  // namespace ffvo::synth
