// A textured, lit triangle-mesh renderer for the OpenGL 3.3 core table (gl_functions.h), drawing
// into its own framebuffer object with two colour attachments: RGBA8 colour and the view-space
// depth z as a 32-bit float (GL_R32F). The float attachment is what makes metric depth exact: it
// is the interpolated camera-frame z of the visible surface, not a value recovered from a
// non-linear 24-bit depth buffer. Pixels that no mesh covers read z = 0 (the sky pass writes 0).
//
// Geometry lives in world coordinates with +z up; the caller supplies the matrices (see
// MeshFrame). Used by the synthetic-world generator (tools/synth).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ffvo/viewer/gl_functions.h"

namespace ffvo::gl {

struct MeshVertex {
  float position[3];
  float normal[3];   // need not face the camera: lighting is two-sided
  float uv[2];       // texture coordinates; textures repeat
  uint8_t tint[4];   // multiplies the texture colour (RGBA8, 255 = unchanged)
};

// RGBA8 texels, row 0 first (row 0 is texture coordinate t = 0). Width and height need not be
// powers of two.
struct TextureImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
};

// Everything a frame needs; matrices are column-major 4x4.
struct MeshFrame {
  float world_to_clip[16];
  float view_forward[3];      // unit camera forward axis in world: z_view = dot(fwd, p - cam)
  float camera_position[3];
  float frag_to_ray[16];      // upper 3x3: (gl_FragCoord.x, .y, 1) -> world ray direction
  float sun_direction[3];     // unit, pointing towards the sun
  float ambient = 0.45f, diffuse = 0.6f;
  float fog_color[3] = {0.75f, 0.8f, 0.85f};
  float fog_density = 0.004f; // per metre of distance
  float sky_zenith[3] = {0.25f, 0.45f, 0.8f};
  float sky_horizon[3] = {0.75f, 0.8f, 0.85f};
  float sky_ground[3] = {0.4f, 0.4f, 0.38f};
  float cloud_cover = 0.4f;   // 0 clear .. 1 overcast
  float cloud_offset[2] = {0.f, 0.f};
};

class MeshRenderer {
 public:
  // `gl` must outlive the renderer and its context must be current. Throws ffvo::Error when the
  // size is not positive or the framebuffer/shaders cannot be made.
  MeshRenderer(const Functions& gl, int width, int height);
  ~MeshRenderer();
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  // Uploads a texture (mipmapped, repeating); returns its id.
  int add_texture(const TextureImage& image);
  // Uploads an indexed triangle list drawn with texture `texture`; returns the mesh id.
  int add_mesh(const std::vector<MeshVertex>& vertices, const std::vector<uint32_t>& indices,
               int texture);
  size_t mesh_count() const { return meshes_.size(); }

  // The listed meshes with depth testing, then the sky wherever none was drawn.
  void render(const MeshFrame& frame, const std::vector<int>& meshes);

  // Read back the last frame, top row first: RGBA8 (width*height*4) and view z (width*height).
  void read_color(std::vector<uint8_t>* rgba) const;
  void read_view_z(std::vector<float>* z) const;

 private:
  struct Mesh {
    unsigned vao = 0, vbo = 0, ibo = 0;
    int index_count = 0;
    int texture = 0;
  };
  void check(const char* what) const;

  const Functions& gl_;
  int width_, height_;
  unsigned fbo_ = 0, color_rb_ = 0, z_rb_ = 0, depth_rb_ = 0;
  unsigned mesh_program_ = 0, sky_program_ = 0, sky_vao_ = 0;
  std::vector<unsigned> textures_;
  std::vector<Mesh> meshes_;
};

}  // namespace ffvo::gl
