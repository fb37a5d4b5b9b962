#include "ffvo/viewer/gl_functions.h"

#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo::gl {

const char* load_functions(Functions* f, GetProcFn get_proc) {
#define FFVO_GL_LOAD(ret, name, params)                                        \
  f->name = reinterpret_cast<ret(APIENTRY*) params>(get_proc("gl" #name));     \
  if (!f->name) return "gl" #name;
  FFVO_GL_FUNCTIONS(FFVO_GL_LOAD)
#undef FFVO_GL_LOAD
  return nullptr;
}

namespace {

GLuint compile(const Functions& gl, GLenum type, const char* src, const std::string& what) {
  const GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    gl.GetShaderInfoLog(s, sizeof(log) - 1, nullptr, log);
    gl.DeleteShader(s);
    throw Error(what + ": " + (type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                " shader does not compile: " + log);
  }
  return s;
}

}  // namespace

GLuint link_program(const Functions& gl, const char* vs_src, const char* fs_src, const std::string& what) {
  const GLuint vs = compile(gl, GL_VERTEX_SHADER, vs_src, what);
  GLuint fs = 0;
  try {
    fs = compile(gl, GL_FRAGMENT_SHADER, fs_src, what);
  } catch (...) {
    gl.DeleteShader(vs);
    throw;
  }
  const GLuint p = gl.CreateProgram();
  gl.AttachShader(p, vs);
  gl.AttachShader(p, fs);
  gl.LinkProgram(p);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    gl.GetProgramInfoLog(p, sizeof(log) - 1, nullptr, log);
    gl.DeleteProgram(p);
    throw Error(what + ": shader program does not link: " + log);
  }
  return p;
}

}  // namespace ffvo::gl
