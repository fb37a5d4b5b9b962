// A framebuffer object of one size (RGBA8 colour, 24-bit depth) and reading it back into a
// top-row-first Image: shared by the single-image and the many-frame offscreen renderers.
#pragma once
#include <string>
#include <vector>

#include "ffvo/runtime/error.h"
#include "ffvo/viewer/gl_functions.h"
#include "ffvo/viewer/image.h"

namespace ffvo::viewer {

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
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;
  void bind() const { gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_); }

 private:
  const gl::Functions& gl_;
  GLuint fbo_ = 0, rb_[2] = {0, 0};
};

// The bound framebuffer's w x h pixels, top row first (GL reads bottom row first).
inline Image read_image(const gl::Functions& gl, int w, int h) {
  std::vector<uint8_t> rgba(size_t(w) * h * 4);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  if (gl.GetError() != GL_NO_ERROR) throw Error("offscreen: reading the image back failed");
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.resize(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    const uint8_t* src = rgba.data() + size_t(h - 1 - y) * w * 4;
    uint8_t* dst = img.rgb.data() + size_t(y) * w * 3;
    for (int x = 0; x < w; ++x)
      for (int a = 0; a < 3; ++a) dst[x * 3 + a] = src[x * 4 + a];
  }
  return img;
}

}  // namespace ffvo::viewer
