// An OSMesa (llvmpipe) OpenGL 3.3 core context that needs no display and no X server: the
// default backend of the CLI and the tests. Rendering goes into framebuffer objects the caller
// makes; the context's own buffer is a 1x1 placeholder.
#pragma once
#include <memory>

#include "ffvo/viewer/gl_functions.h"

namespace ffvo::gl {

class OffscreenContext {
 public:
  // Creates the context and makes it current on this thread. Throws ffvo::Error with the reason
  // (no OSMesa, no core profile, a missing entry point) on failure.
  OffscreenContext();
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  const Functions& gl() const { return fns_; }
  void make_current();
  const char* renderer() const;  // glGetString(GL_RENDERER), never null after construction

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Functions fns_;
};

}  // namespace ffvo::gl
