// Renders into a framebuffer object of the requested size (the OSMesa context's own buffer is
// a 1x1 placeholder) and reads it back, bottom row first, into a top-row-first Image.
#include "ffvo/viewer/offscreen.h"

#include <chrono>
#include <string>

#include "ffvo/runtime/error.h"
#include "ffvo/viewer/offscreen_context.h"

namespace ffvo::viewer {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class Framebuffer {
 public:
  Framebuffer(const gl::Functions& gl, int w, int h) : gl_(gl) {
    gl.GenFramebuffers(1, &fbo_);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl.GenRenderbuffers(2, rb_);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rb_[0]);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_[0]);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rb_[1]);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_[1]);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw Error("offscreen: cannot make a " + std::to_string(w) + "x" + std::to_string(h) +
                  " framebuffer");
  }
  ~Framebuffer() {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.DeleteRenderbuffers(2, rb_);
    gl_.DeleteFramebuffers(1, &fbo_);
  }

 private:
  const gl::Functions& gl_;
  GLuint fbo_ = 0, rb_[2] = {0, 0};
};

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
  std::vector<uint8_t> rgba(size_t(camera.width) * camera.height * 4);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, camera.width, camera.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  if (gl.GetError() != GL_NO_ERROR) throw Error("offscreen: reading the image back failed");
  Image img;
  img.width = camera.width;
  img.height = camera.height;
  img.rgb.resize(size_t(camera.width) * camera.height * 3);
  bool any = false;
  for (int y = 0; y < camera.height; ++y) {
    const uint8_t* src = rgba.data() + size_t(camera.height - 1 - y) * camera.width * 4;
    uint8_t* dst = img.rgb.data() + size_t(y) * camera.width * 3;
    for (int x = 0; x < camera.width; ++x) {
      for (int a = 0; a < 3; ++a) {
        dst[x * 3 + a] = src[x * 4 + a];
        any = any || src[x * 4 + a] != opt.background[a];
      }
    }
  }
  t.readback_s = seconds_since(t0);
  if (!any)
    throw Error("the rendered image is all background: nothing in the view was drawn");
  if (stats) *stats = r.stats();
  if (timing) *timing = t;
  return img;
}

}  // namespace ffvo::viewer
