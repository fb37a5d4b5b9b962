// Renders into a framebuffer object of the requested size (the OSMesa context's own buffer is
// a 1x1 placeholder) and reads it back, bottom row first, into a top-row-first Image.
#include "ffvo/viewer/offscreen.h"

#include <chrono>
#include <string>

#include "ffvo/runtime/error.h"
#include "ffvo/viewer/offscreen_context.h"
#include "framebuffer.h"

namespace ffvo::viewer {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Image render_offscreen(const Scene& s, const Camera& camera, const RenderOptions& opt,
                       RenderStats* stats, OffscreenTiming* timing) {
  check_scene(s, "scene");
  Scene drawn = s;  // what will actually be drawn must be in view
  if (!opt.show_points) drawn.points = PointsView{};
  if (!opt.show_trajectories) drawn.trajectories.clear();
  if (count_visible(drawn, camera, 1) == 0) {
    size_t poses = 0;
    for (const TrajectoryView& t : s.trajectories) poses += t.count;
    throw Error("the view contains nothing: none of the " + std::to_string(s.points.count) +
                " points and " + std::to_string(poses) +
                " trajectory poses is inside the camera's view (check the view and frame)");
  }
  gl::OffscreenContext ctx;
  const gl::Functions& gl = ctx.gl();
  Framebuffer fb(gl, camera.width, camera.height);
  auto t0 = std::chrono::steady_clock::now();
  Renderer r(gl);
  r.set_scene(s, opt);
  gl.Finish();
  OffscreenTiming t;
  t.upload_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  r.draw(camera, opt);
  gl.Finish();
  t.draw_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  Image img = read_image(gl, camera.width, camera.height);
  bool any = false;
  for (size_t i = 0; i < img.rgb.size() && !any; i += 3)
    any = img.rgb[i] != opt.background[0] || img.rgb[i + 1] != opt.background[1] || img.rgb[i + 2] != opt.background[2];
  t.readback_s = seconds_since(t0);
  if (!any)
    throw Error("the rendered image is all background: nothing in the view was drawn");
  if (stats) *stats = r.stats();
  if (timing) *timing = t;
  return img;
}

}  // namespace ffvo::viewer

namespace ffvo::viewer {

struct OffscreenRenderer::Impl {
  gl::OffscreenContext ctx;
  Framebuffer fb;
  Renderer renderer;
  int width, height;
  Impl(int w, int h) : fb(ctx.gl(), w, h), renderer(ctx.gl()), width(w), height(h) {}
};

OffscreenRenderer::OffscreenRenderer(const Scene& s, const RenderOptions& opt, int width, int height) {
  check_scene(s, "scene");
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw Error("offscreen: image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is outside 1..16384");
  impl_.reset(new Impl(width, height));
  impl_->renderer.set_scene(s, opt);
}

OffscreenRenderer::~OffscreenRenderer() = default;

Image OffscreenRenderer::render(const Camera& camera, const RenderOptions& opt,
                                const std::vector<TrajectoryView>& trajectories) {
  if (camera.width != impl_->width || camera.height != impl_->height)
    throw Error("offscreen: the camera is not the renderer's size");
  impl_->ctx.make_current();
  impl_->fb.bind();
  impl_->renderer.set_trajectories(trajectories);
  impl_->renderer.draw(camera, opt);
  impl_->ctx.gl().Finish();
  return read_image(impl_->ctx.gl(), camera.width, camera.height);
}

const RenderStats& OffscreenRenderer::stats() const { return impl_->renderer.stats(); }

}  // namespace ffvo::viewer
