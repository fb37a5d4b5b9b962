// The OpenGL 3.3 core entry points the project uses, as a table of function pointers filled
// through a backend's proc-address call (OSMesaGetProcAddress or glfwGetProcAddress). Calling
// through this table, never through plain gl* symbols, is what lets libOSMesa and the system
// libGL live in one binary without one silently swallowing the other's calls (spec/deps.md).
// Include this instead of any GL header; it uses glcorearb.h's types and enums only.
#pragma once
#include <string>
#define GL_GLEXT_PROTOTYPES 0
#include <GL/glcorearb.h>

namespace ffvo::gl {

// X(return type, name, parameter list)
#define FFVO_GL_FUNCTIONS(X)                                                                 \
  X(const GLubyte*, GetString, (GLenum))                                                     \
  X(GLenum, GetError, (void))                                                                \
  X(void, GetIntegerv, (GLenum, GLint*))                                                     \
  X(void, Viewport, (GLint, GLint, GLsizei, GLsizei))                                        \
  X(void, ClearColor, (GLfloat, GLfloat, GLfloat, GLfloat))                                  \
  X(void, ClearDepth, (GLdouble))                                                            \
  X(void, Clear, (GLbitfield))                                                               \
  X(void, Enable, (GLenum))                                                                  \
  X(void, Disable, (GLenum))                                                                 \
  X(void, DepthFunc, (GLenum))                                                               \
  X(void, DepthMask, (GLboolean))                                                            \
  X(void, BlendFunc, (GLenum, GLenum))                                                       \
  X(void, LineWidth, (GLfloat))                                                              \
  X(void, PixelStorei, (GLenum, GLint))                                                      \
  X(void, ReadPixels, (GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void*))               \
  X(void, Finish, (void))                                                                    \
  X(void, Flush, (void))                                                                     \
  X(void, DrawArrays, (GLenum, GLint, GLsizei))                                              \
  X(void, DrawElements, (GLenum, GLsizei, GLenum, const void*))                              \
  X(void, GenVertexArrays, (GLsizei, GLuint*))                                               \
  X(void, BindVertexArray, (GLuint))                                                         \
  X(void, DeleteVertexArrays, (GLsizei, const GLuint*))                                      \
  X(void, GenBuffers, (GLsizei, GLuint*))                                                    \
  X(void, BindBuffer, (GLenum, GLuint))                                                      \
  X(void, BufferData, (GLenum, GLsizeiptr, const void*, GLenum))                             \
  X(void, BufferSubData, (GLenum, GLintptr, GLsizeiptr, const void*))                        \
  X(void, DeleteBuffers, (GLsizei, const GLuint*))                                           \
  X(void, EnableVertexAttribArray, (GLuint))                                                 \
  X(void, VertexAttribPointer, (GLuint, GLint, GLenum, GLboolean, GLsizei, const void*))     \
  X(void, VertexAttribIPointer, (GLuint, GLint, GLenum, GLsizei, const void*))               \
  X(GLuint, CreateShader, (GLenum))                                                          \
  X(void, ShaderSource, (GLuint, GLsizei, const GLchar* const*, const GLint*))               \
  X(void, CompileShader, (GLuint))                                                           \
  X(void, GetShaderiv, (GLuint, GLenum, GLint*))                                             \
  X(void, GetShaderInfoLog, (GLuint, GLsizei, GLsizei*, GLchar*))                            \
  X(void, DeleteShader, (GLuint))                                                            \
  X(GLuint, CreateProgram, (void))                                                           \
  X(void, AttachShader, (GLuint, GLuint))                                                    \
  X(void, LinkProgram, (GLuint))                                                             \
  X(void, GetProgramiv, (GLuint, GLenum, GLint*))                                            \
  X(void, GetProgramInfoLog, (GLuint, GLsizei, GLsizei*, GLchar*))                           \
  X(void, UseProgram, (GLuint))                                                              \
  X(void, DeleteProgram, (GLuint))                                                           \
  X(GLint, GetUniformLocation, (GLuint, const GLchar*))                                      \
  X(void, Uniform1i, (GLint, GLint))                                                         \
  X(void, Uniform1f, (GLint, GLfloat))                                                       \
  X(void, Uniform2f, (GLint, GLfloat, GLfloat))                                              \
  X(void, Uniform3f, (GLint, GLfloat, GLfloat, GLfloat))                                     \
  X(void, Uniform4f, (GLint, GLfloat, GLfloat, GLfloat, GLfloat))                            \
  X(void, UniformMatrix4fv, (GLint, GLsizei, GLboolean, const GLfloat*))                     \
  X(void, GenTextures, (GLsizei, GLuint*))                                                   \
  X(void, BindTexture, (GLenum, GLuint))                                                     \
  X(void, ActiveTexture, (GLenum))                                                           \
  X(void, TexImage2D, (GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum, GLenum, const void*)) \
  X(void, TexParameteri, (GLenum, GLenum, GLint))                                            \
  X(void, GenerateMipmap, (GLenum))                                                          \
  X(void, DeleteTextures, (GLsizei, const GLuint*))                                          \
  X(void, GenFramebuffers, (GLsizei, GLuint*))                                               \
  X(void, BindFramebuffer, (GLenum, GLuint))                                                 \
  X(void, FramebufferTexture2D, (GLenum, GLenum, GLenum, GLuint, GLint))                     \
  X(void, FramebufferRenderbuffer, (GLenum, GLenum, GLenum, GLuint))                         \
  X(GLenum, CheckFramebufferStatus, (GLenum))                                                \
  X(void, DeleteFramebuffers, (GLsizei, const GLuint*))                                      \
  X(void, GenRenderbuffers, (GLsizei, GLuint*))                                              \
  X(void, BindRenderbuffer, (GLenum, GLuint))                                                \
  X(void, RenderbufferStorage, (GLenum, GLenum, GLsizei, GLsizei))                           \
  X(void, DeleteRenderbuffers, (GLsizei, const GLuint*))                                     \
  X(void, DrawBuffers, (GLsizei, const GLenum*))                                             \
  X(void, ReadBuffer, (GLenum))                                                              \
  X(void, PolygonOffset, (GLfloat, GLfloat))                                                 \
  X(void, CullFace, (GLenum))

struct Functions {
#define FFVO_GL_MEMBER(ret, name, params) ret(APIENTRY* name) params = nullptr;
  FFVO_GL_FUNCTIONS(FFVO_GL_MEMBER)
#undef FFVO_GL_MEMBER
};

using GetProcFn = void* (*)(const char* name);

// Fills `f` through `get_proc` ("gl" is prefixed to each name). Returns the name of the first
// entry point that could not be loaded, or nullptr when all were found.
const char* load_functions(Functions* f, GetProcFn get_proc);

// Compiles and links a vertex + fragment shader pair; throws ffvo::Error naming `what` and
// carrying the driver's log when either stage fails (nothing is left allocated then).
GLuint link_program(const Functions& gl, const char* vs_src, const char* fs_src, const std::string& what);

}  // namespace ffvo::gl
