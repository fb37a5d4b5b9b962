// One shader program (position + RGBA8 colour, a point size) draws everything: points by
// chunk VBOs, lines for trajectories / frustums / grid, and the pixel-space overlay.
#include "ffvo/viewer/renderer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "colour_map.h"
#include "draw_lists.h"
#include "edl_pass.h"
#include "ffvo/map/lod_octree.h"
#include "ffvo/runtime/error.h"
#include "ffvo/viewer/lod_view.h"
#include "lod_cache.h"
#include "vertex_layout.h"

namespace ffvo::viewer {

namespace {

constexpr size_t kChunkPoints = size_t(1) << 20;  // 16 MB a VBO

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 colour;
uniform mat4 mvp;
uniform float point_size;
out vec4 v_colour;
void main() {
  gl_Position = mvp * vec4(position, 1.0);
  gl_PointSize = point_size;
  v_colour = colour;
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec4 v_colour;
out vec4 frag;
void main() { frag = v_colour; }
)";

struct Chunk {
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
};

}  // namespace

struct Renderer::Impl {
  gl::Functions gl;
  GLuint program = 0;
  GLint loc_mvp = -1, loc_point_size = -1;
  std::vector<Chunk> chunks;
  GLuint dyn_vao = 0, dyn_vbo = 0;  // per-frame lines and overlay
  Scene scene;
  ColourRange range;
  ColourMode uploaded_mode = ColourMode::kRgb;
  size_t uploaded_budget = ~size_t(0);
  double ground_height = 0;
  std::unique_ptr<EdlPass> edl;  // made on first use
  std::unique_ptr<LodCache> lod;  // a LOD scene's nodes on the GPU
  std::vector<uint32_t> lod_drawn;  // resident nodes of the last selection


  void free_chunks() {
    for (Chunk& c : chunks) {
      gl.DeleteBuffers(1, &c.vbo);
      gl.DeleteVertexArrays(1, &c.vao);
    }
    chunks.clear();
  }

  void draw_list(const std::vector<Vertex>& v, GLenum mode) {
    if (v.empty()) return;
    gl.BindVertexArray(dyn_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, dyn_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(Vertex)), v.data(), GL_STREAM_DRAW);
    gl.DrawArrays(mode, 0, GLsizei(v.size()));
  }

  void set_mvp(const Mat4& m) {
    float f[16];
    for (int i = 0; i < 16; ++i) f[i] = float(m[i]);
    gl.UniformMatrix4fv(loc_mvp, 1, GL_FALSE, f);
  }
};

Renderer::Renderer(const gl::Functions& gl) : impl_(new Impl) {
  Impl& m = *impl_;
  m.gl = gl;
  m.program = gl::link_program(gl, kVertexShader, kFragmentShader, "renderer");
  m.loc_mvp = gl.GetUniformLocation(m.program, "mvp");
  m.loc_point_size = gl.GetUniformLocation(m.program, "point_size");
  gl.GenVertexArrays(1, &m.dyn_vao);
  gl.GenBuffers(1, &m.dyn_vbo);
  gl.BindVertexArray(m.dyn_vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, m.dyn_vbo);
  set_vertex_layout(m.gl);
}

Renderer::~Renderer() {
  Impl& m = *impl_;
  m.free_chunks();
  m.lod.reset();
  m.edl.reset();
  m.gl.DeleteBuffers(1, &m.dyn_vbo);
  m.gl.DeleteVertexArrays(1, &m.dyn_vao);
  m.gl.DeleteProgram(m.program);
}

void Renderer::set_scene(const Scene& s, const RenderOptions& opt) {
  check_scene(s, "scene");
  impl_->scene = s;
  impl_->scene.up = normalized(s.up);
  impl_->ground_height = 0;
  if (s.points.count) {
    impl_->ground_height = height_percentile(impl_->scene, 0.05);
  } else {
    double lo = 1e300;
    for (const TrajectoryView& t : s.trajectories)
      for (size_t i = 0; i < t.count; ++i)
        lo = std::min(lo, t.positions[i * 3] * impl_->scene.up.x + t.positions[i * 3 + 1] * impl_->scene.up.y +
                              t.positions[i * 3 + 2] * impl_->scene.up.z);
    impl_->ground_height = lo < 1e300 ? lo : 0;
  }
  impl_->uploaded_budget = ~size_t(0);
  impl_->lod.reset();
  impl_->lod_drawn.clear();
  if (s.lod) impl_->lod.reset(new LodCache(impl_->gl, *s.lod));
  update_points(opt);
}

void Renderer::set_trajectories(const std::vector<TrajectoryView>& t) { impl_->scene.trajectories = t; }

void Renderer::update_points(const RenderOptions& opt) {
  Impl& m = *impl_;
  if (m.uploaded_budget == opt.point_budget && m.uploaded_mode == opt.colour) return;
  const Scene& s = m.scene;
  if (m.lod) {  // nodes are read by draw(); here only their colouring and the cap change
    if (m.uploaded_mode != opt.colour || m.uploaded_budget == ~size_t(0)) {
      check_lod_colour_mode(*s.lod, opt.colour);  // before the sample's own, less helpful, complaint
      m.range = colour_range(s, opt.colour);  // from the sample: the top levels of the tree
      m.lod->set_colouring({opt.colour, m.range, s.up});
    }
    // Memory follows the budget: the selection plus half as much again of recently seen nodes.
    m.lod->set_cap(opt.point_budget ? opt.point_budget + opt.point_budget / 2 : ~size_t(0));
    m.uploaded_budget = opt.point_budget;
    m.uploaded_mode = opt.colour;
    stats_ = RenderStats{};
    stats_.lod = true;
    stats_.points_total = s.lod->info().points;
    return;
  }
  m.range = colour_range(s, opt.colour);
  m.free_chunks();
  const size_t n = s.points.count;
  const size_t stride = (opt.point_budget && n > opt.point_budget)
                            ? (n + opt.point_budget - 1) / opt.point_budget : 1;
  std::vector<Vertex> staging;
  staging.reserve(std::min(kChunkPoints, n / stride + 1));
  size_t drawn = 0;
  auto flush = [&] {
    if (staging.empty()) return;
    Chunk c;
    m.gl.GenVertexArrays(1, &c.vao);
    m.gl.GenBuffers(1, &c.vbo);
    m.gl.BindVertexArray(c.vao);
    m.gl.BindBuffer(GL_ARRAY_BUFFER, c.vbo);
    m.gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(staging.size() * sizeof(Vertex)), staging.data(),
                    GL_STATIC_DRAW);
    set_vertex_layout(m.gl);
    c.count = GLsizei(staging.size());
    m.chunks.push_back(c);
    staging.clear();
  };
  for (size_t i = 0; i < n; i += stride) {
    const float* p = s.points.xyz + i * 3;
    const auto col = point_colour(s, opt.colour, m.range, i);
    staging.push_back({p[0], p[1], p[2], col[0], col[1], col[2], 255});
    ++drawn;
    if (staging.size() == kChunkPoints) flush();
  }
  flush();
  m.uploaded_budget = opt.point_budget;
  m.uploaded_mode = opt.colour;
  stats_.points_total = n;
  stats_.points_drawn = drawn;
  stats_.chunks = m.chunks.size();
  if (m.gl.GetError() != GL_NO_ERROR)
    throw Error("renderer: OpenGL could not take the point buffers (out of memory?)");
}

void Renderer::draw(const Camera& camera, const RenderOptions& opt) {
  Impl& m = *impl_;
  const gl::Functions& gl = m.gl;
  update_points(opt);
  if (m.lod) {  // choose the nodes for this camera, read what is missing (up to the load budget)
    LodSelectOptions so;
    so.point_budget = opt.point_budget;
    so.min_spacing_px = opt.lod_error_px > 0 ? opt.lod_error_px : opt.point_size;
    const LodSelection sel = select_lod_nodes(m.scene.lod->info(), m.scene.lod->nodes(), camera, so);
    m.lod->load(sel.nodes, opt.lod_load_points);
    m.lod_drawn.clear();
    size_t drawn = 0;
    const std::vector<map::LodNode>& nodes = m.scene.lod->nodes();
    for (uint32_t i : sel.nodes)
      if (m.lod->resident(i)) m.lod_drawn.push_back(i), drawn += nodes[i].count;
    stats_.points_drawn = drawn;
    stats_.points_selected = sel.points;
    stats_.nodes_selected = sel.nodes.size();
    stats_.nodes_drawn = m.lod_drawn.size();
    stats_.nodes_loaded = m.lod->loads();
    stats_.nodes_cached = m.lod->nodes();
    stats_.points_cached = m.lod->points();
    stats_.peak_points_cached = m.lod->peak_points();
  }
  gl.Viewport(0, 0, camera.width, camera.height);
  gl.ClearColor(opt.background[0] / 255.0f, opt.background[1] / 255.0f, opt.background[2] / 255.0f, 1.0f);
  gl.ClearDepth(1.0);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Enable(GL_PROGRAM_POINT_SIZE);
  gl.Disable(GL_BLEND);
  gl.UseProgram(m.program);
  m.set_mvp(camera.view_proj());

  auto draw_points = [&] {
    gl.Uniform1f(m.loc_point_size, opt.point_size);
    for (const Chunk& c : m.chunks) {
      gl.BindVertexArray(c.vao);
      gl.DrawArrays(GL_POINTS, 0, c.count);
    }
    for (uint32_t i : m.lod_drawn) m.lod->draw(i);
  };
  // Eye-dome lighting needs the clip range to linearize depth; cameras made by hand may lack it.
  const bool edl = opt.edl && opt.show_points && (!m.chunks.empty() || !m.lod_drawn.empty()) && camera.near > 0 &&
                   camera.far > camera.near;
  if (edl) {  // points first, shaded into the bound framebuffer with their depth; lines after
    if (!m.edl) m.edl.reset(new EdlPass(gl));
    m.edl->begin(camera);
    gl.UseProgram(m.program);
    draw_points();
    m.edl->end(camera, opt);
    gl.UseProgram(m.program);
  }

  DrawLists lists;
  build_world_lists(m.scene, camera, opt, m.ground_height, &lists);
  gl.Uniform1f(m.loc_point_size, 1.0f);
  gl.LineWidth(1.0f);
  m.draw_list(lists.grid, GL_LINES);

  if (opt.show_points && !edl) draw_points();
  m.draw_list(lists.image, GL_TRIANGLES);
  gl.LineWidth(1.0f);
  m.draw_list(lists.frustums, GL_LINES);
  gl.LineWidth(opt.line_width);
  m.draw_list(lists.trajectory, GL_LINES);
  m.draw_list(lists.segments, GL_LINES);
  gl.LineWidth(1.0f);

  build_overlay(m.scene, camera, opt, stats_, m.range, &lists);
  gl.Disable(GL_DEPTH_TEST);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  m.set_mvp(orthographic(0, camera.width, 0, camera.height, -1, 1));
  m.draw_list(lists.ui_triangles, GL_TRIANGLES);
  m.draw_list(lists.ui_lines, GL_LINES);
  gl.Uniform1f(m.loc_point_size, lists.text_cell);
  m.draw_list(lists.ui_text, GL_POINTS);
  gl.Disable(GL_BLEND);
  gl.BindVertexArray(0);
  gl.GetError();  // wide lines are optional in core profiles; a refusal only thins them
}

}  // namespace ffvo::viewer
