// GLFW window backend. GLFW_INCLUDE_NONE keeps every GL header but glcorearb.h (through
// gl_functions.h) out of this file; entry points come from glfwGetProcAddress.
#include "ffvo/viewer/window.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/viewer/renderer.h"

namespace ffvo::viewer {

namespace {

std::string g_glfw_error;
void on_glfw_error(int code, const char* msg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "GLFW error 0x%x: ", code);
  g_glfw_error = buf + std::string(msg ? msg : "");
}
void* glfw_proc(const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }

int g_glfw_users = 0;

}  // namespace

struct WindowViewer::Impl {
  GLFWwindow* window = nullptr;
  gl::Functions gl;
  std::unique_ptr<Renderer> renderer;
  bool dragging = false, panning = false;
  double last_x = 0, last_y = 0, last_time = 0;
  // The fitted top-down camera for a framebuffer size (fitting walks every point).
  int fit_w = 0, fit_h = 0;
  Camera fit;
};

WindowViewer::WindowViewer(const Scene& s, const RenderOptions& opt, const WindowOptions& wopt)
    : impl_(new Impl), scene_(s), opt_(opt), wopt_(wopt), view_(wopt.view) {
  check_scene(s, "scene");
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display)
    throw Error("window viewer: no display (DISPLAY is not set); use `ffvo render` for an "
                "offscreen image, or run under xvfb-run");
  glfwSetErrorCallback(on_glfw_error);
  if (g_glfw_users == 0 && !glfwInit()) throw Error("window viewer: GLFW cannot start: " + g_glfw_error);
  ++g_glfw_users;
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_VISIBLE, wopt.visible ? GLFW_TRUE : GLFW_FALSE);
  impl_->window = glfwCreateWindow(wopt.width, wopt.height, wopt.title.c_str(), nullptr, nullptr);
  if (!impl_->window) {
    if (--g_glfw_users == 0) glfwTerminate();
    throw Error("window viewer: cannot open an OpenGL 3.3 core window: " + g_glfw_error);
  }
  glfwMakeContextCurrent(impl_->window);
  glfwSwapInterval(1);
  if (const char* missing = gl::load_functions(&impl_->gl, glfw_proc)) {
    glfwDestroyWindow(impl_->window);
    if (--g_glfw_users == 0) glfwTerminate();
    throw Error(std::string("window viewer: missing OpenGL entry point ") + missing);
  }
  impl_->renderer.reset(new Renderer(impl_->gl));
  impl_->renderer->set_scene(scene_, opt_);
  orbit_ = orbit_fit(scene_);
  scene_.up = normalized(scene_.up);
  top_.up = scene_.up;

  glfwSetWindowUserPointer(impl_->window, this);
  glfwSetKeyCallback(impl_->window, [](GLFWwindow* w, int k, int, int action, int) {
    if (action == GLFW_PRESS || action == GLFW_REPEAT)
      static_cast<WindowViewer*>(glfwGetWindowUserPointer(w))->key(k);
  });
  glfwSetMouseButtonCallback(impl_->window, [](GLFWwindow* w, int button, int action, int) {
    auto* v = static_cast<WindowViewer*>(glfwGetWindowUserPointer(w));
    const bool down = action == GLFW_PRESS;
    if (button == GLFW_MOUSE_BUTTON_LEFT) v->impl_->dragging = down;
    if (button == GLFW_MOUSE_BUTTON_RIGHT || button == GLFW_MOUSE_BUTTON_MIDDLE) v->impl_->panning = down;
    glfwGetCursorPos(w, &v->impl_->last_x, &v->impl_->last_y);
  });
  glfwSetCursorPosCallback(impl_->window, [](GLFWwindow* w, double x, double y) {
    auto* v = static_cast<WindowViewer*>(glfwGetWindowUserPointer(w));
    const double dx = x - v->impl_->last_x, dy = y - v->impl_->last_y;
    v->impl_->last_x = x, v->impl_->last_y = y;
    if (v->impl_->dragging || v->impl_->panning) v->drag(dx, dy, v->impl_->panning);
  });
  glfwSetScrollCallback(impl_->window, [](GLFWwindow* w, double, double dy) {
    static_cast<WindowViewer*>(glfwGetWindowUserPointer(w))->scroll(dy);
  });
  impl_->last_time = glfwGetTime();
}

WindowViewer::~WindowViewer() {
  if (impl_->window) {
    glfwMakeContextCurrent(impl_->window);
    impl_->renderer.reset();
    glfwDestroyWindow(impl_->window);
    if (--g_glfw_users == 0) glfwTerminate();
  }
}

namespace {
size_t followed_count(const Scene& s) { return s.trajectories.empty() ? 0 : s.trajectories[0].count; }
}  // namespace

Camera WindowViewer::camera() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(impl_->window, &w, &h);
  w = std::max(1, w), h = std::max(1, h);
  switch (view_) {
    case ViewMode::kChase:
      if (followed_count(scene_)) {
        ChaseSpec c;
        c.frame = std::min(frame_, followed_count(scene_) - 1);
        return chase_camera(scene_, c, w, h);
      }
      [[fallthrough]];
    case ViewMode::kOrbit: {
      OrbitSpec o = orbit_;
      if (playing_ && followed_count(scene_)) {  // follow-camera playback: orbit the current pose
        const double* p = scene_.trajectories[0].positions + std::min(frame_, followed_count(scene_) - 1) * 3;
        o.target = {p[0], p[1], p[2]};
      }
      return orbit_camera(scene_, o, w, h);
    }
    case ViewMode::kTopDown:
    default: {
      if (impl_->fit_w != w || impl_->fit_h != h) {
        impl_->fit = top_down_camera(scene_, top_, w, h);
        impl_->fit_w = w, impl_->fit_h = h;
      }
      const Camera& base = impl_->fit;
      TopDownSpec t = top_;
      t.fit = false;
      t.metres_per_pixel = base.metres_per_pixel / top_zoom_;
      const Vec3 right{base.view[0], base.view[4], base.view[8]};
      const Vec3 north{base.view[1], base.view[5], base.view[9]};
      t.north = north;
      t.centre = base.centre + right * top_pan_x_ + north * top_pan_y_;
      if (playing_ && followed_count(scene_)) {
        const double* p = scene_.trajectories[0].positions + std::min(frame_, followed_count(scene_) - 1) * 3;
        t.centre = {p[0], p[1], p[2]};
      }
      return top_down_camera(scene_, t, w, h);
    }
  }
}

void WindowViewer::render_frame() {
  glfwMakeContextCurrent(impl_->window);
  impl_->gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  RenderOptions o = opt_;
  if (scene_.lod && !o.lod_load_points) o.lod_load_points = wopt_.lod_points_per_frame;
  impl_->renderer->draw(camera(), o);
}

const RenderStats& WindowViewer::render_stats() const { return impl_->renderer->stats(); }

Image WindowViewer::read_back_buffer() {
  glfwMakeContextCurrent(impl_->window);
  int w = 0, h = 0;
  glfwGetFramebufferSize(impl_->window, &w, &h);
  std::vector<uint8_t> rgba(size_t(w) * h * 4);
  impl_->gl.ReadBuffer(GL_BACK);
  impl_->gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  impl_->gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.resize(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int a = 0; a < 3; ++a)
        img.rgb[(size_t(y) * w + x) * 3 + a] = rgba[(size_t(h - 1 - y) * w + x) * 4 + a];
  return img;
}

std::string WindowViewer::screenshot() {
  render_frame();
  const Image img = read_back_buffer();
  make_dirs(wopt_.screenshot_dir);
  char name[64];
  std::snprintf(name, sizeof name, "/ffvo_view_%03d.png", shots_++);
  const std::string path = wopt_.screenshot_dir + name;
  write_png(path, img);
  return path;
}

bool WindowViewer::step() {
  glfwPollEvents();
  const double now = glfwGetTime();
  const double dt = now - impl_->last_time;
  impl_->last_time = now;
  const size_t n = followed_count(scene_);
  if (playing_ && n) {
    play_clock_ += dt * wopt_.playback_fps;
    const size_t adv = size_t(play_clock_);
    play_clock_ -= double(adv);
    frame_ = std::min(n - 1, frame_ + adv);
    if (frame_ == n - 1) playing_ = false;
  }
  render_frame();
  glfwSwapBuffers(impl_->window);
  return !glfwWindowShouldClose(impl_->window);
}

void WindowViewer::run() {
  while (step()) {
  }
}

namespace {

// The colour modes after `m` that the points can show (C cycles through them).
ColourMode next_colour(const Scene& s, ColourMode m) {
  const ColourMode order[] = {ColourMode::kRgb, ColourMode::kChunk, ColourMode::kFrame, ColourMode::kConfidence,
                              ColourMode::kHeight, ColourMode::kMono};
  const size_t n = sizeof order / sizeof order[0];
  size_t at = 0;
  while (at < n && order[at] != m) ++at;
  for (size_t k = 1; k <= n; ++k) {
    const ColourMode c = order[(at + k) % n];
    if ((c == ColourMode::kChunk && !s.points.chunk) || (c == ColourMode::kFrame && !s.points.frame) ||
        (c == ColourMode::kConfidence && !s.points.confidence))
      continue;
    return c;
  }
  return m;
}

}  // namespace

void WindowViewer::key(int k) {
  if (key_handler_) {
    bool changed = false;
    if (key_handler_(k, &scene_, &opt_, &changed)) {
      if (changed) {  // new points: upload them and frame the new content
        glfwMakeContextCurrent(impl_->window);
        check_scene(scene_, "scene");
        impl_->renderer->set_scene(scene_, opt_);
        scene_.up = normalized(scene_.up);
        top_.up = scene_.up;
        orbit_ = orbit_fit(scene_);
        impl_->fit_w = impl_->fit_h = 0;
        top_zoom_ = 1, top_pan_x_ = top_pan_y_ = 0;
        frame_ = std::min(frame_, followed_count(scene_) ? followed_count(scene_) - 1 : 0);
      }
      return;
    }
  }
  const size_t n = followed_count(scene_);
  switch (k) {
    case GLFW_KEY_1: opt_.colour = ColourMode::kRgb; break;
    case GLFW_KEY_2: opt_.colour = ColourMode::kHeight; break;
    case GLFW_KEY_3:
      if (scene_.points.confidence || !scene_.points.count) opt_.colour = ColourMode::kConfidence;
      break;
    case GLFW_KEY_4:
      if (scene_.points.frame || !scene_.points.count) opt_.colour = ColourMode::kFrame;
      break;
    case GLFW_KEY_5: opt_.colour = ColourMode::kMono; break;
    case GLFW_KEY_6:
      if (scene_.points.chunk || !scene_.points.count) opt_.colour = ColourMode::kChunk;
      break;
    case GLFW_KEY_C: opt_.colour = next_colour(scene_, opt_.colour); break;
    case GLFW_KEY_E: opt_.edl = !opt_.edl; break;
    case GLFW_KEY_V:
      view_ = view_ == ViewMode::kTopDown ? ViewMode::kChase
              : view_ == ViewMode::kChase ? ViewMode::kOrbit : ViewMode::kTopDown;
      break;
    case GLFW_KEY_T: opt_.show_trajectories = !opt_.show_trajectories; break;
    case GLFW_KEY_F: opt_.show_frustums = !opt_.show_frustums; break;
    case GLFW_KEY_G: opt_.show_grid = !opt_.show_grid; break;
    case GLFW_KEY_B: opt_.show_scale_bar = !opt_.show_scale_bar; break;
    case GLFW_KEY_L: opt_.show_legend = !opt_.show_legend; break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: opt_.point_size = std::min(16.0f, opt_.point_size + 1); break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: opt_.point_size = std::max(1.0f, opt_.point_size - 1); break;
    case GLFW_KEY_SPACE:
      playing_ = !playing_ && n > 0;
      if (playing_ && frame_ + 1 >= n) frame_ = 0;
      break;
    case GLFW_KEY_RIGHT: if (n) frame_ = std::min(n - 1, frame_ + 1); break;
    case GLFW_KEY_LEFT: if (frame_ > 0) --frame_; break;
    case GLFW_KEY_P: std::printf("screenshot: %s\n", screenshot().c_str()); break;
    case GLFW_KEY_R:
      orbit_ = orbit_fit(scene_);
      top_zoom_ = 1, top_pan_x_ = top_pan_y_ = 0;
      break;
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: glfwSetWindowShouldClose(impl_->window, GLFW_TRUE); break;
    default: break;
  }
}

void WindowViewer::drag(double dx, double dy, bool pan) {
  if (view_ == ViewMode::kTopDown) {  // top-down has no orbit: either button pans
    const Camera c = camera();
    top_pan_x_ -= dx * c.metres_per_pixel;
    top_pan_y_ += dy * c.metres_per_pixel;
    return;
  }
  if (view_ == ViewMode::kChase) view_ = ViewMode::kOrbit;  // dragging leaves the chase camera
  if (pan) {
    const Camera c = camera();
    const Vec3 right{c.view[0], c.view[4], c.view[8]}, upv{c.view[1], c.view[5], c.view[9]};
    const double k = orbit_.distance * 0.0015;
    orbit_.target = orbit_.target - right * (dx * k) + upv * (dy * k);
  } else {
    orbit_.yaw_deg -= dx * 0.3;
    orbit_.pitch_deg = std::max(-89.0, std::min(89.0, orbit_.pitch_deg + dy * 0.3));
  }
}

void WindowViewer::scroll(double dy) {
  const double f = std::pow(0.88, dy);
  if (view_ == ViewMode::kTopDown)
    top_zoom_ = std::max(1e-3, std::min(1e5, top_zoom_ / f));
  else
    orbit_.distance = std::max(1e-9, orbit_.distance * f);  // no metric floor: a run may span 0.3 units
}

}  // namespace ffvo::viewer
