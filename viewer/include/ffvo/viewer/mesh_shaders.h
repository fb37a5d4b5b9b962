// GLSL 330 sources of the mesh renderer (mesh_renderer.h): the lit, fogged, textured mesh pass
// and the procedural sky pass. Both write colour to location 0 and view z to location 1.
#pragma once

namespace ffvo::gl {

extern const char* const kMeshVertexShader;
extern const char* const kMeshFragmentShader;
extern const char* const kSkyVertexShader;
extern const char* const kSkyFragmentShader;

}  // namespace ffvo::gl
