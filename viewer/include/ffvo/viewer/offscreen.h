// The offscreen backend: OSMesa (llvmpipe), no display and no X server. Renders a scene into a
// framebuffer object and reads it back; output is byte-identical from run to run.
#pragma once
#include <memory>
#include <vector>

#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/image.h"
#include "ffvo/viewer/render_options.h"
#include "ffvo/viewer/renderer.h"
#include "ffvo/viewer/scene.h"

namespace ffvo::viewer {

struct OffscreenTiming {
  double upload_s = 0, draw_s = 0, readback_s = 0;
};

// Throws ffvo::Error when the scene is empty or not finite (check_scene), when the camera sees
// none of it ("the view contains nothing"), or when the image comes out all background.
Image render_offscreen(const Scene& s, const Camera& camera, const RenderOptions& opt,
                       RenderStats* stats = nullptr, OffscreenTiming* timing = nullptr);

// Many frames of one scene (a fly-through video): one context, the points uploaded once, each
// frame drawn with its own camera and trajectories (e.g. cut to the current pose).
class OffscreenRenderer {
 public:
  // Throws ffvo::Error on an empty / non-finite scene, a bad size or no OSMesa context.
  OffscreenRenderer(const Scene& s, const RenderOptions& opt, int width, int height);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;
  // `trajectories` must stay alive until the next call; the camera must be width x height.
  Image render(const Camera& camera, const RenderOptions& opt, const std::vector<TrajectoryView>& trajectories);
  const RenderStats& stats() const;  // of the last render (a LOD scene: its nodes and cache)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffvo::viewer
