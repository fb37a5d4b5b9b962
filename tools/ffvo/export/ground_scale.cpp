#include "ground_scale.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "ffvo/runtime/error.h"

namespace ffvo::exporter {

namespace {

double median_of(std::vector<double> v) {
  auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitY();  // unit, pointing down (n.y > 0)
  double d = 0;                                  // n . p = d for points on the plane; d > 0: below the camera
};

// Least-squares plane through the points (smallest principal axis of their scatter).
bool fit_plane(const std::vector<Eigen::Vector3d>& pts, const std::vector<size_t>& idx, Plane* out) {
  if (idx.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i : idx) mean += pts[i];
  mean /= double(idx.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (size_t i : idx) {
    Eigen::Vector3d q = pts[i] - mean;
    C += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  if (es.info() != Eigen::Success) return false;
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.y() < 0) n = -n;
  out->n = n;
  out->d = n.dot(mean);
  return std::isfinite(out->d);
}

}  // namespace

FramePlane fit_ground_plane(const PointMapsView& m, size_t frame, const GroundOptions& opt) {
  FramePlane r;
  const size_t pixels = size_t(m.width) * size_t(m.height);
  const float* P = m.points + frame * pixels * 3;
  const float* L = m.conf_logits + frame * pixels;
  const double logit_thr = std::log(opt.conf_threshold / (1 - opt.conf_threshold));
  std::vector<Eigen::Vector3d> pts;
  size_t start = pixels / 2;  // the lower half of the image
  size_t n_lower = pixels - start;
  size_t step = std::max<size_t>(1, n_lower / (opt.max_samples * 2));
  if (step > 1 && step % 2 == 0) ++step;
  for (size_t i = start; i < pixels; i += step) {
    if (!(L[i] > logit_thr)) continue;
    const float* p = P + 3 * i;
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && p[2] > 0 && p[1] > 0)) continue;
    pts.emplace_back(p[0], p[1], p[2]);
  }
  r.candidates = pts.size();
  if (pts.size() < opt.min_inliers) return r;
  const double cos_tilt = std::cos(opt.max_tilt_deg * M_PI / 180);
  std::mt19937 rng(uint32_t(1234567u + frame * 7919u));
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  Plane best;
  size_t best_count = 0;
  for (int it = 0; it < opt.ransac_iterations; ++it) {
    const auto &a = pts[pick(rng)], &b = pts[pick(rng)], &c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    double len = n.norm();
    if (!(len > 0)) continue;
    n /= len;
    if (n.y() < 0) n = -n;
    if (n.y() < cos_tilt) continue;
    double d = n.dot(a);
    if (!(d > 0)) continue;  // the road is below the camera
    double band = opt.inlier_rel * d;
    size_t count = 0;
    for (const auto& p : pts) count += std::abs(n.dot(p) - d) < band;
    // Ties go to the lower plane: the road, not a sidewalk or a car roof above it.
    if (count > best_count || (count == best_count && d > best.d)) {
      best_count = count;
      best.n = n;
      best.d = d;
    }
  }
  if (best_count < opt.min_inliers) return r;
  // Refine: least squares on the inliers, twice (the band follows the refined distance).
  Plane pl = best;
  std::vector<size_t> in;
  for (int round = 0; round < 3; ++round) {
    in.clear();
    double band = opt.inlier_rel * pl.d;
    for (size_t i = 0; i < pts.size(); ++i)
      if (std::abs(pl.n.dot(pts[i]) - pl.d) < band) in.push_back(i);
    if (round == 2) break;
    Plane q;
    if (!fit_plane(pts, in, &q) || q.n.y() < cos_tilt || !(q.d > 0)) break;
    pl = q;
  }
  r.inliers = in.size();
  r.height = pl.d;
  r.tilt_deg = std::acos(std::min(1.0, pl.n.y())) * 180 / M_PI;
  r.ok = r.inliers >= opt.min_inliers && double(r.inliers) >= opt.min_inlier_fraction * double(pts.size());
  return r;
}

ChunkHeight chunk_camera_height(const PointMapsView& m, const GroundOptions& opt) {
  ChunkHeight c;
  c.frames = m.frames;
  std::vector<double> h;
  for (size_t f = 0; f < m.frames; ++f) {
    FramePlane p = fit_ground_plane(m, f, opt);
    if (p.ok) h.push_back(p.height);
  }
  c.usable_frames = h.size();
  if (h.empty() || double(h.size()) < opt.min_usable_frames * double(m.frames)) return c;
  c.height = median_of(h);
  std::vector<double> dev;
  for (double v : h) dev.push_back(std::abs(v - c.height));
  c.spread = median_of(dev) / c.height;
  c.ok = c.height > 0 && std::isfinite(c.height);
  return c;
}

MetricScale metric_scale(const std::vector<ChunkHeight>& heights, const std::vector<double>& chunk_scale,
                         double camera_height_m) {
  if (!(camera_height_m > 0) || !std::isfinite(camera_height_m))
    throw Error("--camera-height: must be a positive number of metres");
  if (heights.size() != chunk_scale.size()) throw Error("metric scale: one chunk scale per chunk needed");
  MetricScale s;
  s.camera_height_m = camera_height_m;
  s.chunks = heights.size();
  std::vector<double> world;
  Json per = Json::array();
  for (size_t k = 0; k < heights.size(); ++k) {
    const auto& h = heights[k];
    Json j = Json::object();
    j["chunk"] = (unsigned long long)k;
    j["frames"] = (unsigned long long)h.frames;
    j["frames_with_road"] = (unsigned long long)h.usable_frames;
    j["usable"] = h.ok;
    if (h.ok) {
      double w = h.height * chunk_scale[k];
      world.push_back(w);
      j["height_chunk_units"] = h.height;
      j["height_world_units"] = w;
      j["spread"] = h.spread;
    } else {
      s.chunks_without_road.push_back(int64_t(k));
    }
    per.push_back(j);
  }
  s.usable_chunks = world.size();
  if (world.empty())
    throw Error("--camera-height: no chunk shows a usable road plane below the camera, so the scale is unknown");
  double h_world = median_of(world);
  s.factor = camera_height_m / h_world;
  s.report = Json::object();
  s.report["camera_height_m"] = camera_height_m;
  s.report["camera_height_world_units"] = h_world;
  s.report["factor"] = s.factor;
  s.report["usable_chunks"] = (unsigned long long)s.usable_chunks;
  Json none = Json::array();
  for (int64_t k : s.chunks_without_road) none.push_back((long long)k);
  s.report["chunks_without_road"] = none;
  s.report["chunks"] = per;
  return s;
}

}  // namespace ffvo::exporter
