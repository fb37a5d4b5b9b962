#include "edl_pass.h"

#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo::viewer {

namespace {

// A full-screen triangle from gl_VertexID, no vertex buffer.
const char* kEdlVertex = R"(#version 330 core
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

// Depth is linearized to the distance along the view axis; perspective views compare log2 of
// it (Potree's scale-free response), orthographic views the distance over the view's span
// (divided by ln 2, so a step reads the same as in a perspective view of the same span).
const char* kEdlFragment = R"(#version 330 core
uniform sampler2D u_colour;
uniform sampler2D u_depth;
uniform int u_ortho;
uniform float u_near, u_far, u_span;
uniform float u_strength, u_radius;
out vec4 frag;
float depth_value(float d) {
  float ndc = 2.0 * d - 1.0;
  if (u_ortho == 1) return 0.5 * (ndc * (u_far - u_near) + (u_far + u_near)) / (u_span * 0.693147);
  return log2(2.0 * u_far * u_near / ((u_far + u_near) - ndc * (u_far - u_near)));
}
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  float d = texelFetch(u_depth, p, 0).r;
  if (d >= 1.0) discard;  // no point here: the background stays
  float c = depth_value(d);
  ivec2 size = textureSize(u_depth, 0);
  float sum = 0.0;
  for (int k = 0; k < 8; ++k) {
    float a = 0.785398 * float(k);
    ivec2 q = clamp(p + ivec2(round(u_radius * vec2(cos(a), sin(a)))), ivec2(0), size - 1);
    float dn = texelFetch(u_depth, q, 0).r;
    if (dn < 1.0) sum += max(0.0, c - depth_value(dn));
  }
  float shade = exp(-u_strength * 300.0 * sum / 8.0);
  frag = vec4(texelFetch(u_colour, p, 0).rgb * shade, 1.0);
  gl_FragDepth = d;
}
)";

}  // namespace

EdlPass::EdlPass(const gl::Functions& gl) : gl_(gl) {
  program_ = gl::link_program(gl, kEdlVertex, kEdlFragment, "eye-dome lighting");
  gl.GenVertexArrays(1, &vao_);
}

EdlPass::~EdlPass() {
  if (fbo_) gl_.DeleteFramebuffers(1, &fbo_);
  if (colour_) gl_.DeleteTextures(1, &colour_);
  if (depth_) gl_.DeleteTextures(1, &depth_);
  gl_.DeleteVertexArrays(1, &vao_);
  gl_.DeleteProgram(program_);
}

void EdlPass::resize(int w, int h) {
  if (w == w_ && h == h_ && fbo_) return;
  if (!fbo_) gl_.GenFramebuffers(1, &fbo_);
  if (!colour_) gl_.GenTextures(1, &colour_);
  if (!depth_) gl_.GenTextures(1, &depth_);
  gl_.BindTexture(GL_TEXTURE_2D, colour_);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl_.BindTexture(GL_TEXTURE_2D, depth_);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, w, h, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl_.BindTexture(GL_TEXTURE_2D, 0);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour_, 0);
  gl_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_, 0);
  if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("eye-dome lighting: cannot make a " + std::to_string(w) + "x" + std::to_string(h) +
                " depth framebuffer");
  w_ = w, h_ = h;
}

void EdlPass::begin(const Camera& camera) {
  gl_.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &saved_fbo_);
  resize(camera.width, camera.height);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.Viewport(0, 0, camera.width, camera.height);
  gl_.ClearColor(0, 0, 0, 0);
  gl_.ClearDepth(1.0);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void EdlPass::end(const Camera& camera, const RenderOptions& opt) {
  gl_.BindFramebuffer(GL_FRAMEBUFFER, GLuint(saved_fbo_));
  gl_.Viewport(0, 0, camera.width, camera.height);
  gl_.UseProgram(program_);
  gl_.ActiveTexture(GL_TEXTURE0);
  gl_.BindTexture(GL_TEXTURE_2D, colour_);
  gl_.ActiveTexture(GL_TEXTURE0 + 1);
  gl_.BindTexture(GL_TEXTURE_2D, depth_);
  gl_.Uniform1i(gl_.GetUniformLocation(program_, "u_colour"), 0);
  gl_.Uniform1i(gl_.GetUniformLocation(program_, "u_depth"), 1);
  gl_.Uniform1i(gl_.GetUniformLocation(program_, "u_ortho"), camera.orthographic ? 1 : 0);
  gl_.Uniform1f(gl_.GetUniformLocation(program_, "u_near"), float(camera.near));
  gl_.Uniform1f(gl_.GetUniformLocation(program_, "u_far"), float(camera.far));
  gl_.Uniform1f(gl_.GetUniformLocation(program_, "u_span"), float(camera.span > 0 ? camera.span : 1.0));
  gl_.Uniform1f(gl_.GetUniformLocation(program_, "u_strength"), opt.edl_strength);
  gl_.Uniform1f(gl_.GetUniformLocation(program_, "u_radius"), opt.edl_radius);
  gl_.Enable(GL_DEPTH_TEST);
  gl_.DepthFunc(GL_ALWAYS);  // the points' own depth, whatever the target held
  gl_.BindVertexArray(vao_);
  gl_.DrawArrays(GL_TRIANGLES, 0, 3);
  gl_.DepthFunc(GL_LESS);
  gl_.BindTexture(GL_TEXTURE_2D, 0);
  gl_.ActiveTexture(GL_TEXTURE0);
  gl_.BindTexture(GL_TEXTURE_2D, 0);
}

}  // namespace ffvo::viewer
