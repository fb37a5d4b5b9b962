// The window backend: a GLFW window (needs an X server; Xvfb will do) with orbit / pan / zoom,
// keyboard toggles, follow-camera playback and a screenshot key, drawing through the same
// Renderer as the offscreen backend.
//
//   mouse: left drag orbit, right or middle drag pan, wheel zoom
//   1 2 3 4 5 6  colour by RGB / height / confidence / frame / one grey / chunk    E  eye-dome lighting
//   C        cycle the colour modes the points support
//   V        cycle view: top-down, chase, orbit      T  trajectories    F  frustums
//   G        ground grid    B  scale bar    L  legend    + -  point size
//   SPACE    play / pause the follow camera    LEFT RIGHT  step one frame
//   P        screenshot (PNG in the screenshot folder)    R  reset the view    ESC Q  quit
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/image.h"
#include "ffvo/viewer/render_options.h"
#include "ffvo/viewer/renderer.h"
#include "ffvo/viewer/scene.h"

namespace ffvo::viewer {

enum class ViewMode { kTopDown, kChase, kOrbit };

struct WindowOptions {
  int width = 1280, height = 720;
  std::string title = "ffvo view";
  std::string screenshot_dir = ".";
  ViewMode view = ViewMode::kTopDown;
  bool visible = true;
  double playback_fps = 30;   // frames of the followed trajectory per second
  // A LOD scene: points of missing nodes read per frame at most (0: all the view needs), so a
  // frame stays interactive and the picture refines over the next frames.
  size_t lod_points_per_frame = 500000;
};

// Keys a caller handles itself (`ffvo view RUN_DIR`: next chunk, worst pair), asked before the
// viewer's own. Returns true when it used the key; it may then have replaced *scene (whose
// arrays it owns, alive until its next change) and set *changed: the viewer re-uploads the
// points and refits the view before drawing again.
using KeyHandler = std::function<bool(int glfw_key, Scene* scene, RenderOptions* opt, bool* changed)>;

class WindowViewer {
 public:
  // Throws ffvo::Error when there is no display (DISPLAY unset), GLFW cannot start or the
  // window has no OpenGL 3.3 core context; also check_scene's errors.
  WindowViewer(const Scene& s, const RenderOptions& opt, const WindowOptions& wopt);
  ~WindowViewer();
  WindowViewer(const WindowViewer&) = delete;
  WindowViewer& operator=(const WindowViewer&) = delete;

  void run();                   // until the window closes
  bool step();                  // one event poll + frame; false once the window should close
  void render_frame();          // draw into the back buffer (no swap)
  Image read_back_buffer();     // what render_frame drew
  std::string screenshot();     // renders and writes a PNG; returns its path

  // Input as the GLFW callbacks deliver it (GLFW key codes), for scripted use and tests.
  void key(int glfw_key);
  void drag(double dx, double dy, bool pan);
  void scroll(double dy);
  void set_key_handler(KeyHandler h) { key_handler_ = std::move(h); }

  const RenderOptions& options() const { return opt_; }
  const RenderStats& render_stats() const;  // of the last frame drawn
  ViewMode view_mode() const { return view_; }
  size_t follow_frame() const { return frame_; }
  Camera camera() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Scene scene_;
  RenderOptions opt_;
  WindowOptions wopt_;
  ViewMode view_;
  OrbitSpec orbit_;
  TopDownSpec top_;
  double top_zoom_ = 1, top_pan_x_ = 0, top_pan_y_ = 0;
  size_t frame_ = 0;
  bool playing_ = false;
  double play_clock_ = 0;
  int shots_ = 0;
  KeyHandler key_handler_;
};

}  // namespace ffvo::viewer
