#include "ffvo/synth/scene_renderer.h"

#include <algorithm>
#include <cmath>

#include "ffvo/runtime/error.h"
#include "ffvo/synth/rng.h"

namespace ffvo::synth {

Atmosphere make_atmosphere(uint64_t seed, Split split) {
  Rng rng(hash_ints(seed, 0xa7705u));
  Atmosphere a;
  double el = rng.uniform(25, 65) * M_PI / 180, az = rng.uniform(0, 2 * M_PI);
  a.sun = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  a.ambient = float(rng.uniform(0.40, 0.50));
  a.diffuse = float(rng.uniform(0.50, 0.68));
  const bool train = split == Split::kTrain;
  const double zb = rng.uniform(0.7, 0.9);
  a.zenith[0] = float(train ? 0.22 * zb : 0.30 * zb);
  a.zenith[1] = float(train ? 0.42 * zb : 0.45 * zb);
  a.zenith[2] = float(train ? 0.82 * zb : 0.75 * zb);
  const double hb = rng.uniform(0.85, 1.0);
  a.horizon[0] = float(train ? 0.76 * hb : 0.82 * hb);
  a.horizon[1] = float(train ? 0.81 * hb : 0.80 * hb);
  a.horizon[2] = float(train ? 0.88 * hb : 0.78 * hb);
  a.fog_density = float(rng.uniform(0.0015, 0.005));
  a.cloud_cover = float(rng.uniform(0.1, 0.75));
  a.cloud_offset[0] = float(rng.uniform(0, 100));
  a.cloud_offset[1] = float(rng.uniform(0, 100));
  return a;
}

SceneRenderer::SceneRenderer(const gl::Functions& gl, const Intrinsics& k, int supersample,
                             const WorldMesh& world, const TextureSet& textures, const Atmosphere& atm)
    : k_(k),
      kss_(supersampled(k, supersample)),
      ss_(supersample),
      renderer_(gl, k.width * supersample, k.height * supersample),
      atm_(atm) {
  if (supersample < 1 || supersample % 2 == 0)
    throw Error("synth: supersampling factor must be odd (1, 3, 5), got " + std::to_string(supersample));
  for (const auto& img : textures.images) renderer_.add_texture(img);
  for (const auto& [key, ch] : world.chunks()) {
    if (ch.indices.empty()) continue;
    int id = renderer_.add_mesh(ch.vertices, ch.indices, int(ch.material));
    chunks_.push_back({id, int(ch.material), ch.detail, ch.lo, ch.hi});
  }
  // Draw order by material, so one texture bind serves many chunks.
  std::stable_sort(chunks_.begin(), chunks_.end(),
                   [](const ChunkRef& a, const ChunkRef& b) { return a.material < b.material; });
}

bool SceneRenderer::visible(const ChunkRef& c, const Pose& pose) const {
  if (c.detail) {
    Eigen::Vector3d nearest = pose.t.cwiseMax(c.lo).cwiseMin(c.hi);
    if ((nearest - pose.t).norm() > kDetailRange) return false;
  }
  // Outside if all eight corners are beyond one of the view-frustum planes.
  int out[6] = {0, 0, 0, 0, 0, 0};
  const double W = k_.width, H = k_.height, m = 2.0;  // margin in pixels
  for (int n = 0; n < 8; ++n) {
    Eigen::Vector3d p((n & 1) ? c.hi.x() : c.lo.x(), (n & 2) ? c.hi.y() : c.lo.y(), (n & 4) ? c.hi.z() : c.lo.z());
    Eigen::Vector3d q = pose.to_camera(p);
    out[0] += q.z() < kNear;
    out[1] += q.z() > kFar;
    out[2] += k_.fx * q.x() > (W - 0.5 - k_.cx + m) * q.z();
    out[3] += -k_.fx * q.x() > (k_.cx + 0.5 + m) * q.z();
    out[4] += k_.fy * q.y() > (H - 0.5 - k_.cy + m) * q.z();
    out[5] += -k_.fy * q.y() > (k_.cy + 0.5 + m) * q.z();
  }
  for (int i = 0; i < 6; ++i)
    if (out[i] == 8) return false;
  return true;
}

void SceneRenderer::render(const Pose& pose, FrameImage* out) {
  gl::MeshFrame f;
  world_to_clip(kss_, pose, kNear, kFar, f.world_to_clip);
  frag_to_ray(kss_, pose, f.frag_to_ray);
  for (int d = 0; d < 3; ++d) {
    f.view_forward[d] = float(pose.R(d, 2));
    f.camera_position[d] = float(pose.t[d]);
    f.sun_direction[d] = float(atm_.sun[d]);
    f.fog_color[d] = atm_.horizon[d];
    f.sky_horizon[d] = atm_.horizon[d];
    f.sky_zenith[d] = atm_.zenith[d];
    f.sky_ground[d] = 0.8f * atm_.horizon[d];
  }
  f.ambient = atm_.ambient;
  f.diffuse = atm_.diffuse;
  f.fog_density = atm_.fog_density;
  f.cloud_cover = atm_.cloud_cover;
  f.cloud_offset[0] = atm_.cloud_offset[0];
  f.cloud_offset[1] = atm_.cloud_offset[1];
  std::vector<int> draw;
  for (const auto& c : chunks_)
    if (visible(c, pose)) draw.push_back(c.mesh);
  drawn_ = draw.size();
  renderer_.render(f, draw);
  renderer_.read_color(&rgba_);
  renderer_.read_view_z(&z_);

  const int W = k_.width, H = k_.height, S = ss_, WS = W * S;
  out->width = W;
  out->height = H;
  out->rgb.resize(size_t(W) * H * 3);
  out->z.resize(size_t(W) * H);
  const int n = S * S, half = n / 2;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int acc[3] = {half, half, half};  // rounds to nearest
      for (int sy = 0; sy < S; ++sy) {
        const uint8_t* row = rgba_.data() + (size_t(y * S + sy) * WS + size_t(x * S)) * 4;
        for (int sx = 0; sx < S; ++sx)
          for (int c = 0; c < 3; ++c) acc[c] += row[sx * 4 + c];
      }
      uint8_t* o = out->rgb.data() + (size_t(y) * W + x) * 3;
      for (int c = 0; c < 3; ++c) o[c] = uint8_t(acc[c] / n);
      out->z[size_t(y) * W + x] = z_[size_t(y * S + S / 2) * WS + size_t(x * S + S / 2)];
    }
}

}  // namespace ffvo::synth
