// KITTI chunk simulator: a procedural world along the ground-truth path, ray-cast point maps and
// the noise model of kitti_sim.h.
#include "ffvo/postopt/kitti_sim.h"
#include "ffvo/postopt/sim3.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

uint64_t mix(uint64_t x) {  // splitmix64
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double unit(uint64_t h) { return double(h >> 11) * (1.0 / 9007199254740992.0); }
int64_t cell_key(int64_t a, int64_t b) { return a * 1000003 + b; }

struct Cylinder { double x, z, r, height, base_y; };

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return q.normalized().toRotationMatrix();
}

}  // namespace

struct KittiChunkSimulator::World {
  Trajectory gt;
  SimNoise nz;
  uint64_t seed;
  double grid = 12.0, path_cell = 10.0;
  std::unordered_map<int64_t, std::vector<size_t>> path_index;  // 10 m cells -> frames
  std::unordered_map<int64_t, std::vector<Cylinder>> cyl;       // 12 m cells -> cylinders
  std::vector<double> heading;                                 // yaw of each frame
  // Random Fourier features.
  std::vector<Eigen::Vector2d> omega;
  std::vector<double> phase;
  std::vector<int> kind;  // 0 position, 1 heading
  // Drive-long noise processes, per frame: log-scale and rotation drift (identity when off).
  std::vector<double> log_scale;
  std::vector<Eigen::Matrix3d> drift_rot;

  size_t nearest_frame(double x, double z, double* dist) const {
    int64_t cx = int64_t(std::floor(x / path_cell)), cz = int64_t(std::floor(z / path_cell));
    size_t best = 0;
    double bd = INFINITY;
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dz = -1; dz <= 1; ++dz) {
        auto it = path_index.find(cell_key(cx + dx, cz + dz));
        if (it == path_index.end()) continue;
        for (size_t f : it->second) {
          double d = std::hypot(gt.position(f).x() - x, gt.position(f).z() - z);
          if (d < bd) { bd = d; best = f; }
        }
      }
    *dist = bd;
    return best;
  }
  double ground_y(double x, double z) const {  // y is down in KITTI: ground below the camera
    double d;
    size_t f = nearest_frame(x, z, &d);
    return std::isfinite(d) ? gt.position(f).y() + 1.65 : 1.65;
  }
  void build() {
    for (size_t f = 0; f < gt.size(); ++f) {
      Eigen::Vector3d p = gt.position(f);
      path_index[cell_key(int64_t(std::floor(p.x() / path_cell)), int64_t(std::floor(p.z() / path_cell)))].push_back(f);
      Eigen::Vector3d fwd = gt.poses[f].linear().col(2);
      heading.push_back(std::atan2(fwd.x(), fwd.z()));
    }
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (size_t f = 0; f < gt.size(); ++f) { lo = lo.cwiseMin(gt.position(f)); hi = hi.cwiseMax(gt.position(f)); }
    for (int64_t cx = int64_t(std::floor((lo.x() - 90) / grid)); cx <= int64_t(std::ceil((hi.x() + 90) / grid)); ++cx)
      for (int64_t cz = int64_t(std::floor((lo.z() - 90) / grid)); cz <= int64_t(std::ceil((hi.z() + 90) / grid)); ++cz) {
        uint64_t h = mix(seed ^ mix(uint64_t(cell_key(cx, cz))));
        if (unit(h) > 0.75) continue;
        Cylinder c;
        c.x = (double(cx) + 0.5 + 0.5 * (unit(mix(h + 1)) - 0.5)) * grid;
        c.z = (double(cz) + 0.5 + 0.5 * (unit(mix(h + 2)) - 0.5)) * grid;
        c.r = 1.5 + 3.0 * unit(mix(h + 3));
        c.height = 3 + 12 * unit(mix(h + 4));
        double d;
        nearest_frame(c.x, c.z, &d);
        if (d < c.r + 4.0) continue;  // keep the road free
        c.base_y = ground_y(c.x, c.z);
        cyl[cell_key(cx, cz)].push_back(c);
      }
    {
      std::mt19937_64 r(seed ^ 0xd21f7ull);
      std::normal_distribution<double> g;
      double l = 0;
      Eigen::Vector3d rate = Eigen::Vector3d::Zero();
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      const double sr = nz.rot_drift_deg * M_PI / 180.0 * std::sqrt(1 - 0.98 * 0.98);
      for (size_t f = 0; f < gt.size(); ++f) {
        if (f > 0) l += nz.log_scale_walk * g(r);
        rate = 0.98 * rate + sr * Eigen::Vector3d(g(r), g(r), g(r));
        if (f > 0 && rate.norm() > 0) R = R * Eigen::AngleAxisd(rate.norm(), rate.normalized()).toRotationMatrix();
        log_scale.push_back(l);
        drift_rot.push_back(R);
      }
    }
    std::mt19937_64 rng(seed ^ 0xfeedull);
    std::uniform_real_distribution<double> U(0, 1);
    for (int k = 0; k < nz.feature_dim; ++k) {
      bool pos = k < nz.feature_dim * 3 / 4;
      double lambda = pos ? 25 + 75 * U(rng) : 0;
      double a = 2 * M_PI * U(rng);
      omega.emplace_back(pos ? 2 * M_PI / lambda * Eigen::Vector2d(std::cos(a), std::sin(a)) : Eigen::Vector2d(double(1 + k % 2), 0));
      phase.push_back(2 * M_PI * U(rng));
      kind.push_back(pos ? 0 : 1);
    }
  }
  // Nearest hit along a world ray; false = sky.
  bool cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t_hit) const {
    double best = 80.0;
    bool hit = false;
    if (d.y() > 1e-6) {
      double gy = ground_y(o.x(), o.z());
      for (int it = 0; it < 2; ++it) {
        double t = (gy - o.y()) / d.y();
        if (t <= 0) break;
        Eigen::Vector3d p = o + t * d;
        gy = ground_y(p.x(), p.z());
        if (it == 1 && t < best) { best = t; hit = true; }
      }
    }
    Eigen::Vector2d o2(o.x(), o.z()), d2(d.x(), d.z());
    double dn = d2.norm();
    if (dn > 1e-9) {
      for (double s = 0; s <= best * dn + grid; s += grid * 0.5) {
        Eigen::Vector2d p = o2 + (s / dn) * d2;
        int64_t cx = int64_t(std::floor(p.x() / grid)), cz = int64_t(std::floor(p.y() / grid));
        for (int64_t a = -1; a <= 1; ++a)
          for (int64_t b = -1; b <= 1; ++b) {
            auto itc = cyl.find(cell_key(cx + a, cz + b));
            if (itc == cyl.end()) continue;
            for (const Cylinder& c : itc->second) {
              // 2-D ray / circle, in 3-D ray parameter t.
              Eigen::Vector2d oc = o2 - Eigen::Vector2d(c.x, c.z);
              double A = d2.squaredNorm(), B = 2 * oc.dot(d2), C = oc.squaredNorm() - c.r * c.r;
              double disc = B * B - 4 * A * C;
              if (disc < 0) continue;
              double t = (-B - std::sqrt(disc)) / (2 * A);
              if (t <= 0.1 || t >= best) continue;
              Eigen::Vector3d p3 = o + t * d;
              if (p3.y() > c.base_y || p3.y() < c.base_y - c.height) continue;
              best = t;
              hit = true;
            }
          }
      }
    }
    *t_hit = best;
    return hit;
  }
  std::vector<float> feature(size_t f, std::mt19937_64& rng) const {
    std::normal_distribution<double> g;
    std::vector<float> v(size_t(nz.feature_dim));
    Eigen::Vector2d p(gt.position(f).x(), gt.position(f).z());
    for (size_t k = 0; k < v.size(); ++k) {
      double arg = kind[k] == 0 ? omega[k].dot(p) + phase[k] : omega[k].x() * heading[f] + phase[k];
      v[k] = float(std::cos(arg) + nz.feature_noise * g(rng));
    }
    return v;
  }
};

KittiChunkSimulator::KittiChunkSimulator(const Trajectory& gt, const SimNoise& noise, uint64_t seed) : w_(new World) {
  if (gt.size() < 2) throw Error("simulator: ground truth needs at least 2 poses");
  if (noise.width < 4 || noise.height < 2 || noise.feature_dim < 4) throw Error("simulator: point map or feature size too small");
  w_->gt = gt;
  w_->nz = noise;
  w_->seed = seed;
  w_->build();
}

KittiChunkSimulator::~KittiChunkSimulator() { delete w_; }
size_t KittiChunkSimulator::n_frames() const { return w_->gt.size(); }

namespace {

double yaw_between(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  Eigen::Vector3d fa = a.linear().col(2), fb = b.linear().col(2);
  double c = std::clamp(fa.normalized().dot(fb.normalized()), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

uint64_t hash_frames(const std::vector<int64_t>& f) {
  uint64_t h = 0x1234;
  for (int64_t x : f) h = mix(h ^ uint64_t(x));
  return h;
}

}  // namespace

bool KittiChunkSimulator::covisible(int64_t a, int64_t b) const {
  const Trajectory& gt = w_->gt;
  double d = (gt.position(size_t(a)) - gt.position(size_t(b))).norm();
  return d < w_->nz.covisible_dist && yaw_between(gt.poses[size_t(a)], gt.poses[size_t(b)]) < w_->nz.covisible_angle_deg;
}

// One simulated network output. `placed[i]` is where the network believes frame i is (metric,
// world), `geometry[i]` where it really is (what its pixels see).
static ChunkData simulate(const KittiChunkSimulator::World& w, ChunkKind kind, int64_t id,
                          const std::vector<int64_t>& frames, const std::vector<Eigen::Isometry3d>& placed,
                          const std::vector<Eigen::Isometry3d>& geometry, uint64_t seed);

ChunkData KittiChunkSimulator::sequential_chunk(int64_t id, int64_t begin, int64_t end) const {
  if (begin < 0 || end > int64_t(n_frames()) || end - begin < 2)
    throw Error("simulator: chunk frames [" + std::to_string(begin) + ", " + std::to_string(end) + ") invalid");
  std::vector<int64_t> frames;
  std::vector<Eigen::Isometry3d> poses;
  for (int64_t f = begin; f < end; ++f) {
    frames.push_back(f);
    poses.push_back(w_->gt.poses[size_t(f)]);
  }
  return simulate(*w_, ChunkKind::kSequential, id, frames, poses, poses, mix(w_->seed ^ mix(uint64_t(id) * 7 + 1)));
}

ChunkData KittiChunkSimulator::loop_chunk(int64_t id, const std::vector<int64_t>& frames) const {
  for (int64_t f : frames)
    if (f < 0 || f >= int64_t(n_frames())) throw Error("simulator: loop frame " + std::to_string(f) + " out of range");
  // First window, then second: split where consecutive frame numbers stop being adjacent.
  size_t split = frames.size();
  for (size_t i = 1; i < frames.size(); ++i)
    if (std::llabs(frames[i] - frames[i - 1]) > 1) { split = i; break; }
  std::vector<Eigen::Isometry3d> geometry, placed;
  for (int64_t f : frames) geometry.push_back(w_->gt.poses[size_t(f)]);
  placed = geometry;
  if (split < frames.size() && !covisible(frames[split / 2], frames[split + (frames.size() - split) / 2])) {
    // Fooled network: the second window is put where the first one is.
    Eigen::Isometry3d anchor = geometry[0] * geometry[split].inverse();
    for (size_t i = split; i < frames.size(); ++i) placed[i] = anchor * geometry[i];
  }
  return simulate(*w_, ChunkKind::kLoop, id, frames, placed, geometry, mix(w_->seed ^ hash_frames(frames)));
}

static ChunkData simulate(const KittiChunkSimulator::World& w, ChunkKind kind, int64_t id,
                          const std::vector<int64_t>& frames, const std::vector<Eigen::Isometry3d>& placed,
                          const std::vector<Eigen::Isometry3d>& geometry, uint64_t seed) {
  const SimNoise& nz = w.nz;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> U(0, 1);
  ChunkData c;
  c.kind = kind;
  c.id = id;
  c.frames = frames;
  c.width = nz.width;
  c.height = nz.height;
  c.feature_dim = nz.feature_dim;
  const size_t n = frames.size(), hw = c.pixels();
  // The chunk's own gauge.
  Sim3 G;
  G.s = std::exp(std::log(0.1) + g(rng));
  G.R = random_rotation(rng);
  G.t = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 20.0;
  const double ramp = nz.scale_ramp * g(rng) * (kind == ChunkKind::kLoop ? 0.5 : 1.0);
  const double yaw_rate = nz.yaw_rate_deg * M_PI / 180.0 * g(rng);
  const Eigen::Isometry3d T0inv = placed[0].inverse();
  const double fx = (nz.width / 2.0) / std::tan(nz.hfov_deg * M_PI / 360.0), cx = nz.width / 2.0, cy = nz.height / 2.0;
  c.points.resize(n * hw * 3);
  c.conf_logits.resize(n * hw);
  for (size_t i = 0; i < n; ++i) {
    const double u = n > 1 ? double(i) / double(n - 1) - 0.5 : 0.0;
    // Drive-long terms relative to the chunk's first frame: the same for every chunk holding
    // the frame, so overlapping chunks agree on them (and alignment cannot see them).
    const size_t f0 = size_t(frames[0]), fi = size_t(frames[i]);
    const double scale_f = (1.0 + ramp * u) * std::exp(w.log_scale[fi] - w.log_scale[f0]);
    const double point_scale = id == nz.bad_scale_chunk && kind == ChunkKind::kSequential ? 2.0 : 1.0;
    Eigen::Isometry3d rel = T0inv * placed[i];
    Eigen::Matrix3d drift = Eigen::AngleAxisd(yaw_rate * double(i), Eigen::Vector3d::UnitY()).toRotationMatrix() *
                            (w.drift_rot[f0].transpose() * w.drift_rot[fi]);
    Eigen::Vector3d rn(g(rng), g(rng), g(rng));
    rn *= nz.rot_noise_deg * M_PI / 180.0;
    Eigen::Matrix3d Rn = rn.norm() > 0 ? Eigen::AngleAxisd(rn.norm(), rn.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = drift * (scale_f * rel.translation());
    double sig = nz.trans_noise_rel * rel.translation().norm() + nz.trans_noise_abs;
    t += Eigen::Vector3d(g(rng), g(rng), g(rng)) * sig;
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = G.R * (drift * rel.linear() * Rn);
    p.translation() = G * t;
    c.poses.push_back(p);
    // Point map from where the frame really is.
    const Eigen::Isometry3d& T = geometry[i];
    for (size_t px = 0; px < hw; ++px) {
      double xu = (double(px % size_t(nz.width)) + 0.5 - cx) / fx, yv = (double(px / size_t(nz.width)) + 0.5 - cy) / fx;
      Eigen::Vector3d dir = Eigen::Vector3d(xu, yv, 1.0).normalized();
      double th;
      bool hit = w.cast(T.translation(), T.linear() * dir, &th);
      double logit = hit ? 2.5 + 0.5 * g(rng) : -4.0 + 0.5 * g(rng);
      double depth_factor = 1.0 + nz.point_noise_rel * g(rng);
      if (hit && U(rng) < nz.outlier_fraction) {
        depth_factor = 0.4 + 2.1 * U(rng);
        logit = g(rng);
      }
      Eigen::Vector3d local = dir * (th * depth_factor * scale_f * point_scale * G.s);
      float* o = &c.points[(i * hw + px) * 3];
      o[0] = float(local.x());
      o[1] = float(local.y());
      o[2] = float(local.z());
      c.conf_logits[i * hw + px] = float(logit);
    }
    std::vector<float> f = w.feature(size_t(frames[i]), rng);
    c.features.insert(c.features.end(), f.begin(), f.end());
  }
  return c;
}

ChunkData without_frames(const ChunkData& c, const std::vector<int64_t>& drop) {
  ChunkData o = c;
  o.frames.clear();
  o.poses.clear();
  o.features.clear();
  o.points.clear();
  o.conf_logits.clear();
  o.colors.clear();
  const size_t hw = c.pixels(), D = size_t(c.feature_dim);
  for (size_t i = 0; i < c.n_frames(); ++i) {
    if (std::find(drop.begin(), drop.end(), c.frames[i]) != drop.end()) continue;
    o.frames.push_back(c.frames[i]);
    o.poses.push_back(c.poses[i]);
    o.features.insert(o.features.end(), c.features.begin() + long(i * D), c.features.begin() + long((i + 1) * D));
    if (!c.points.empty())
      o.points.insert(o.points.end(), c.points.begin() + long(i * hw * 3), c.points.begin() + long((i + 1) * hw * 3));
    if (!c.conf_logits.empty())
      o.conf_logits.insert(o.conf_logits.end(), c.conf_logits.begin() + long(i * hw), c.conf_logits.begin() + long((i + 1) * hw));
    if (!c.colors.empty())
      o.colors.insert(o.colors.end(), c.colors.begin() + long(i * hw * 3), c.colors.begin() + long((i + 1) * hw * 3));
  }
  if (o.frames.empty()) throw Error("simulator: dropping frames left chunk " + std::to_string(c.id) + " empty");
  return o;
}

}  // namespace ffvo::postopt
