// The one renderer, shared by both backends: it draws into whatever framebuffer is bound in the
// current context, through a gl::Functions table the backend loaded. Points go to the GPU in
// chunks of one VBO each (GL_POINTS); trajectories, frustums and the ground grid are lines; the
// scale bar and the legend are drawn in pixel coordinates with a built-in 5x7 font.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/gl_functions.h"
#include "ffvo/viewer/render_options.h"
#include "ffvo/viewer/scene.h"

namespace ffvo::viewer {

struct RenderStats {
  size_t points_total = 0, points_drawn = 0;  // drawn < total under a point budget
  size_t chunks = 0;
  // A LOD scene: total is the octree's points; nodes selected by the last draw, of them drawn
  // (resident: the window loads a few a frame), nodes read since set_scene, held on the GPU now.
  bool lod = false;
  size_t nodes_selected = 0, nodes_drawn = 0, nodes_loaded = 0, nodes_cached = 0;
  size_t points_selected = 0, points_cached = 0, peak_points_cached = 0;
};

class Renderer {
 public:
  // The context whose functions `gl` holds must be current for the Renderer's whole life.
  explicit Renderer(const gl::Functions& gl);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Copies the scene's points to the GPU, coloured by opt.colour, thinned to opt.point_budget;
  // a LOD scene's nodes are instead read as draw() needs them, at most 1.5 x the budget held.
  // The scene's arrays must stay alive until the next set_scene (trajectories are drawn from them).
  void set_scene(const Scene& s, const RenderOptions& opt);
  // Recolours (and re-thins) the uploaded points when the mode or budget changed.
  void update_points(const RenderOptions& opt);
  // Replaces the trajectories drawn (the points stay uploaded); the arrays must stay alive.
  void set_trajectories(const std::vector<TrajectoryView>& t);
  // Draws into the bound framebuffer, which is camera.width x camera.height.
  void draw(const Camera& camera, const RenderOptions& opt);
  const RenderStats& stats() const { return stats_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RenderStats stats_;
};

}  // namespace ffvo::viewer
