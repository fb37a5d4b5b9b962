#include "ffvo/viewer/gl_functions.h"

#include <string>

namespace ffvo::gl {

const char* load_functions(Functions* f, GetProcFn get_proc) {
#define FFVO_GL_LOAD(ret, name, params)                                        \
  f->name = reinterpret_cast<ret(APIENTRY*) params>(get_proc("gl" #name));     \
  if (!f->name) return "gl" #name;
  FFVO_GL_FUNCTIONS(FFVO_GL_LOAD)
#undef FFVO_GL_LOAD
  return nullptr;
}

}  // namespace ffvo::gl
