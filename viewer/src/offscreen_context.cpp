// OSMesa is asked for a 3.3 core profile; every entry point comes from OSMesaGetProcAddress.
#include "ffvo/viewer/offscreen_context.h"

#include <GL/osmesa.h>

#include <string>
#include <vector>

#include "ffvo/runtime/error.h"

namespace ffvo::gl {

struct OffscreenContext::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> placeholder = std::vector<unsigned char>(4 * 4, 0);
};

namespace {
void* osmesa_proc(const char* name) {
  return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}
}  // namespace

OffscreenContext::OffscreenContext() : impl_(new Impl) {
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->ctx) throw Error("OSMesa: cannot create an OpenGL 3.3 core context");
  make_current();
  if (const char* missing = load_functions(&fns_, osmesa_proc))
    throw Error(std::string("OSMesa: missing OpenGL entry point ") + missing);
  if (!fns_.GetString(GL_RENDERER)) throw Error("OSMesa: glGetString(GL_RENDERER) returned null");
}

OffscreenContext::~OffscreenContext() {
  if (impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

void OffscreenContext::make_current() {
  if (!OSMesaMakeCurrent(impl_->ctx, impl_->placeholder.data(), GL_UNSIGNED_BYTE, 1, 1))
    throw Error("OSMesa: cannot make the context current");
}

const char* OffscreenContext::renderer() const {
  return reinterpret_cast<const char*>(fns_.GetString(GL_RENDERER));
}

}  // namespace ffvo::gl
