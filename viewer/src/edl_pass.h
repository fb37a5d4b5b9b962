// Eye-dome lighting (render_options.h): the points are drawn into this pass's own framebuffer
// (RGBA8 colour and a 32-bit float depth texture), then one full-screen triangle composites
// them into the framebuffer that was bound before, shaded by the depth of 8 neighbours, and
// writes their depth there too so lines drawn afterwards are still hidden behind the points.
// Works for both backends: it saves and restores whatever draw framebuffer is bound.
#pragma once
#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/gl_functions.h"
#include "ffvo/viewer/render_options.h"

namespace ffvo::viewer {

class EdlPass {
 public:
  explicit EdlPass(const gl::Functions& gl);  // compiles the shader; throws ffvo::Error
  ~EdlPass();
  EdlPass(const EdlPass&) = delete;
  EdlPass& operator=(const EdlPass&) = delete;

  // Binds the pass's framebuffer (camera.width x camera.height) and clears it.
  void begin(const Camera& camera);
  // Rebinds the previous framebuffer and composites the shaded points into it.
  void end(const Camera& camera, const RenderOptions& opt);

 private:
  void resize(int w, int h);
  const gl::Functions& gl_;
  GLuint program_ = 0, vao_ = 0, fbo_ = 0, colour_ = 0, depth_ = 0;
  GLint saved_fbo_ = 0;
  int w_ = 0, h_ = 0;
};

}  // namespace ffvo::viewer
