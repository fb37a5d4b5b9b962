#include "ffvo/viewer/mesh_renderer.h"

#include <cstddef>
#include <cstring>
#include <string>

#include "ffvo/runtime/error.h"
#include "ffvo/viewer/mesh_shaders.h"

namespace ffvo::gl {

namespace {

GLint loc(const Functions& gl, unsigned program, const char* name) {
  return gl.GetUniformLocation(program, name);
}

}  // namespace

MeshRenderer::MeshRenderer(const Functions& gl, int width, int height)
    : gl_(gl), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw Error("mesh renderer: bad framebuffer size " + std::to_string(width) + "x" +
                std::to_string(height));
  gl_.GenFramebuffers(1, &fbo_);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  const GLenum formats[3] = {GL_RGBA8, GL_R32F, GL_DEPTH_COMPONENT32F};
  unsigned* rbs[3] = {&color_rb_, &z_rb_, &depth_rb_};
  const GLenum attach[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_DEPTH_ATTACHMENT};
  for (int k = 0; k < 3; ++k) {
    gl_.GenRenderbuffers(1, rbs[k]);
    gl_.BindRenderbuffer(GL_RENDERBUFFER, *rbs[k]);
    gl_.RenderbufferStorage(GL_RENDERBUFFER, formats[k], width, height);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, attach[k], GL_RENDERBUFFER, *rbs[k]);
  }
  const GLenum draw[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  gl_.DrawBuffers(2, draw);
  GLenum status = gl_.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw Error("mesh renderer: framebuffer incomplete (status " + std::to_string(status) + ")");
  mesh_program_ = link_program(gl_, kMeshVertexShader, kMeshFragmentShader, "mesh renderer (mesh)");
  sky_program_ = link_program(gl_, kSkyVertexShader, kSkyFragmentShader, "mesh renderer (sky)");
  gl_.GenVertexArrays(1, &sky_vao_);
  check("setup");
}

MeshRenderer::~MeshRenderer() {
  for (auto& m : meshes_) {
    gl_.DeleteBuffers(1, &m.vbo);
    gl_.DeleteBuffers(1, &m.ibo);
    gl_.DeleteVertexArrays(1, &m.vao);
  }
  if (!textures_.empty()) gl_.DeleteTextures(GLsizei(textures_.size()), textures_.data());
  gl_.DeleteVertexArrays(1, &sky_vao_);
  gl_.DeleteProgram(mesh_program_);
  gl_.DeleteProgram(sky_program_);
  gl_.DeleteRenderbuffers(1, &color_rb_);
  gl_.DeleteRenderbuffers(1, &z_rb_);
  gl_.DeleteRenderbuffers(1, &depth_rb_);
  gl_.DeleteFramebuffers(1, &fbo_);
}

void MeshRenderer::check(const char* what) const {
  GLenum e = gl_.GetError();
  if (e != GL_NO_ERROR)
    throw Error(std::string("mesh renderer: OpenGL error ") + std::to_string(e) + " in " + what);
}

int MeshRenderer::add_texture(const TextureImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != size_t(image.width) * size_t(image.height) * 4)
    throw Error("mesh renderer: texture size does not match its data");
  GLuint t = 0;
  gl_.GenTextures(1, &t);
  gl_.ActiveTexture(GL_TEXTURE0);
  gl_.BindTexture(GL_TEXTURE_2D, t);
  gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA,
                 GL_UNSIGNED_BYTE, image.rgba.data());
  gl_.GenerateMipmap(GL_TEXTURE_2D);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  check("add_texture");
  textures_.push_back(t);
  return int(textures_.size()) - 1;
}

int MeshRenderer::add_mesh(const std::vector<MeshVertex>& vertices,
                           const std::vector<uint32_t>& indices, int texture) {
  if (texture < 0 || texture >= int(textures_.size()))
    throw Error("mesh renderer: mesh names texture " + std::to_string(texture) + " of " +
                std::to_string(textures_.size()));
  for (uint32_t i : indices)
    if (i >= vertices.size()) throw Error("mesh renderer: mesh index out of range");
  Mesh m;
  m.texture = texture;
  m.index_count = int(indices.size());
  gl_.GenVertexArrays(1, &m.vao);
  gl_.BindVertexArray(m.vao);
  gl_.GenBuffers(1, &m.vbo);
  gl_.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
  gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(MeshVertex)),
                 vertices.data(), GL_STATIC_DRAW);
  gl_.GenBuffers(1, &m.ibo);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo);
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(uint32_t)),
                 indices.data(), GL_STATIC_DRAW);
  const GLsizei stride = sizeof(MeshVertex);
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(MeshVertex, position)));
  gl_.EnableVertexAttribArray(1);
  gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(MeshVertex, normal)));
  gl_.EnableVertexAttribArray(2);
  gl_.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(MeshVertex, uv)));
  gl_.EnableVertexAttribArray(3);
  gl_.VertexAttribPointer(3, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                          reinterpret_cast<const void*>(offsetof(MeshVertex, tint)));
  gl_.BindVertexArray(0);
  check("add_mesh");
  meshes_.push_back(m);
  return int(meshes_.size()) - 1;
}

void MeshRenderer::render(const MeshFrame& f, const std::vector<int>& meshes) {
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.Viewport(0, 0, width_, height_);
  gl_.ClearColor(0.f, 0.f, 0.f, 0.f);
  gl_.ClearDepth(1.0);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  gl_.Enable(GL_DEPTH_TEST);
  gl_.Disable(GL_CULL_FACE);
  gl_.DepthFunc(GL_LESS);
  gl_.DepthMask(GL_TRUE);
  gl_.UseProgram(mesh_program_);
  gl_.UniformMatrix4fv(loc(gl_, mesh_program_, "u_world_to_clip"), 1, GL_FALSE, f.world_to_clip);
  gl_.Uniform3f(loc(gl_, mesh_program_, "u_camera"), f.camera_position[0], f.camera_position[1],
                f.camera_position[2]);
  gl_.Uniform3f(loc(gl_, mesh_program_, "u_forward"), f.view_forward[0], f.view_forward[1],
                f.view_forward[2]);
  gl_.Uniform3f(loc(gl_, mesh_program_, "u_sun"), f.sun_direction[0], f.sun_direction[1],
                f.sun_direction[2]);
  gl_.Uniform2f(loc(gl_, mesh_program_, "u_light"), f.ambient, f.diffuse);
  gl_.Uniform3f(loc(gl_, mesh_program_, "u_fog_color"), f.fog_color[0], f.fog_color[1],
                f.fog_color[2]);
  gl_.Uniform1f(loc(gl_, mesh_program_, "u_fog_density"), f.fog_density);
  gl_.Uniform1i(loc(gl_, mesh_program_, "u_texture"), 0);
  gl_.ActiveTexture(GL_TEXTURE0);
  int bound = -1;
  for (int id : meshes) {
    if (id < 0 || id >= int(meshes_.size()))
      throw Error("mesh renderer: no mesh " + std::to_string(id));
    const Mesh& m = meshes_[size_t(id)];
    if (m.texture != bound) {
      gl_.BindTexture(GL_TEXTURE_2D, textures_[size_t(m.texture)]);
      bound = m.texture;
    }
    gl_.BindVertexArray(m.vao);
    gl_.DrawElements(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, nullptr);
  }
  // Sky last, at the far plane with a depth test: its (costly) shader runs only on pixels no
  // mesh covered.
  gl_.DepthFunc(GL_LEQUAL);
  gl_.DepthMask(GL_FALSE);
  gl_.UseProgram(sky_program_);
  gl_.UniformMatrix4fv(loc(gl_, sky_program_, "u_frag_to_ray"), 1, GL_FALSE, f.frag_to_ray);
  gl_.Uniform3f(loc(gl_, sky_program_, "u_zenith"), f.sky_zenith[0], f.sky_zenith[1],
                f.sky_zenith[2]);
  gl_.Uniform3f(loc(gl_, sky_program_, "u_horizon"), f.sky_horizon[0], f.sky_horizon[1],
                f.sky_horizon[2]);
  gl_.Uniform3f(loc(gl_, sky_program_, "u_ground"), f.sky_ground[0], f.sky_ground[1],
                f.sky_ground[2]);
  gl_.Uniform3f(loc(gl_, sky_program_, "u_sun"), f.sun_direction[0], f.sun_direction[1],
                f.sun_direction[2]);
  gl_.Uniform1f(loc(gl_, sky_program_, "u_cloud_cover"), f.cloud_cover);
  gl_.Uniform2f(loc(gl_, sky_program_, "u_cloud_offset"), f.cloud_offset[0], f.cloud_offset[1]);
  gl_.BindVertexArray(sky_vao_);
  gl_.DrawArrays(GL_TRIANGLES, 0, 3);

  gl_.BindVertexArray(0);
  gl_.DepthMask(GL_TRUE);
  check("render");
}

namespace {
// GL rows run bottom to top; callers want the top row first.
template <typename T>
void flip_rows(std::vector<T>* v, size_t row_elems, int rows) {
  std::vector<T> tmp(row_elems);
  for (int y = 0; y < rows / 2; ++y) {
    T* a = v->data() + size_t(y) * row_elems;
    T* b = v->data() + size_t(rows - 1 - y) * row_elems;
    std::memcpy(tmp.data(), a, row_elems * sizeof(T));
    std::memcpy(a, b, row_elems * sizeof(T));
    std::memcpy(b, tmp.data(), row_elems * sizeof(T));
  }
}
}  // namespace

void MeshRenderer::read_color(std::vector<uint8_t>* rgba) const {
  rgba->resize(size_t(width_) * size_t(height_) * 4);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_.ReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba->data());
  check("read_color");
  flip_rows(rgba, size_t(width_) * 4, height_);
}

void MeshRenderer::read_view_z(std::vector<float>* z) const {
  z->resize(size_t(width_) * size_t(height_));
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.ReadBuffer(GL_COLOR_ATTACHMENT1);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_.ReadPixels(0, 0, width_, height_, GL_RED, GL_FLOAT, z->data());
  check("read_view_z");
  flip_rows(z, size_t(width_), height_);
}

}  // namespace ffvo::gl
