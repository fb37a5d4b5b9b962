#include "ffvo/viewer/mesh_shaders.h"

namespace ffvo::gl {

const char* const kMeshVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_tint;
uniform mat4 u_world_to_clip;
uniform vec3 u_camera;
uniform vec3 u_forward;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_tint;
out vec3 v_rel;
out float v_view_z;
void main() {
  gl_Position = u_world_to_clip * vec4(a_position, 1.0);
  // Relative to the camera first, so large world coordinates cancel before the dot product.
  v_rel = a_position - u_camera;
  v_view_z = dot(u_forward, v_rel);
  v_normal = a_normal;
  v_uv = a_uv;
  v_tint = a_tint;
}
)";

const char* const kMeshFragmentShader = R"(#version 330 core
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_tint;
in vec3 v_rel;
in float v_view_z;
uniform sampler2D u_texture;
uniform vec3 u_sun;
uniform vec2 u_light;       // ambient, diffuse
uniform vec3 u_fog_color;
uniform float u_fog_density;
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_z;
void main() {
  vec3 n = normalize(v_normal);
  // Two-sided: light the side that faces the camera, whatever the triangle winding.
  if (dot(n, v_rel) > 0.0) n = -n;
  float sky_light = 0.8 + 0.2 * n.z;
  float light = u_light.x * sky_light + u_light.y * max(dot(n, u_sun), 0.0);
  vec3 c = texture(u_texture, v_uv).rgb * v_tint.rgb * light;
  float fog = 1.0 - exp(-u_fog_density * length(v_rel));
  o_color = vec4(mix(c, u_fog_color, fog), 1.0);
  o_z = v_view_z;
}
)";

// A full-screen triangle from gl_VertexID (no vertex buffer), drawn behind everything.
const char* const kSkyVertexShader = R"(#version 330 core
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  gl_Position = vec4(p, 1.0, 1.0);
}
)";

const char* const kSkyFragmentShader = R"(#version 330 core
uniform mat4 u_frag_to_ray;
uniform vec3 u_zenith;
uniform vec3 u_horizon;
uniform vec3 u_ground;
uniform vec3 u_sun;
uniform float u_cloud_cover;
uniform vec2 u_cloud_offset;
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_z;
// Integer hash value noise: exact integer arithmetic, so every run gives the same clouds.
float hash(ivec2 p) {
  uint h = uint(p.x) * 374761393u + uint(p.y) * 668265263u;
  h = (h ^ (h >> 13)) * 1274126177u;
  h = h ^ (h >> 16);
  return float(h & 0xffffu) / 65535.0;
}
float value_noise(vec2 x) {
  vec2 f = floor(x);
  vec2 t = x - f;
  ivec2 i = ivec2(f);
  t = t * t * (3.0 - 2.0 * t);
  float a = hash(i), b = hash(i + ivec2(1, 0)), c = hash(i + ivec2(0, 1)), d = hash(i + ivec2(1, 1));
  return mix(mix(a, b, t.x), mix(c, d, t.x), t.y);
}
float fbm(vec2 x) {
  float s = 0.0, a = 0.5;
  for (int k = 0; k < 5; ++k) {
    s += a * value_noise(x);
    x = x * 2.03 + vec2(17.1, 5.3);
    a *= 0.5;
  }
  return s;
}
void main() {
  vec3 d = normalize((u_frag_to_ray * vec4(gl_FragCoord.xy, 1.0, 0.0)).xyz);
  vec3 c;
  if (d.z >= 0.0) {
    c = mix(u_horizon, u_zenith, pow(d.z, 0.5));
    // Clouds on a plane above the camera; fade them out towards the horizon.
    vec2 q = d.xy / max(d.z, 0.03) * 0.8 + u_cloud_offset;
    float n = fbm(q);
    float cloud = smoothstep(1.0 - u_cloud_cover, 1.2 - u_cloud_cover, n)
                  * smoothstep(0.0, 0.12, d.z);
    vec3 cloud_color = mix(vec3(0.98), vec3(0.72, 0.74, 0.78), smoothstep(0.5, 1.0, n));
    c = mix(c, cloud_color, 0.9 * cloud);
  } else {
    c = mix(u_horizon, u_ground, min(-d.z * 6.0, 1.0));
  }
  c += vec3(1.0, 0.93, 0.8) * (0.6 * pow(max(dot(d, u_sun), 0.0), 300.0)
                               + 0.15 * pow(max(dot(d, u_sun), 0.0), 12.0));
  o_color = vec4(min(c, vec3(1.0)), 1.0);
  o_z = 0.0;
}
)";

}  // namespace ffvo::gl
