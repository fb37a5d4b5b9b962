// The one vertex layout every point and line buffer of the renderer uses (Vertex: position,
// then RGBA8 normalized), set on the bound VAO / VBO: the scene's point chunks, the LOD node
// cache and the per-frame lists share it.
#pragma once
#include <cstddef>

#include "draw_lists.h"
#include "ffvo/viewer/gl_functions.h"

namespace ffvo::viewer {

inline void set_vertex_layout(const gl::Functions& gl) {
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Vertex), reinterpret_cast<const void*>(offsetof(Vertex, r)));
}

}  // namespace ffvo::viewer
