// pi3's example.py post-processing, for one frame (spec/pi3.md section 11).
#include "ffvo/map/point_filter.h"

#include <algorithm>
#include <cmath>

namespace ffvo::map {

float sigmoid(float logit) { return 1.0f / (1.0f + std::exp(-logit)); }

namespace {

struct V3 {
  float x, y, z;
};
inline V3 sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline V3 add(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Per-pixel unit normals from the four neighbour differences (up, left, down, right), the
// cross products of consecutive pairs summed, as pi3's utilities do; zero where no pair exists.
std::vector<V3> estimate_normals(const PointMapView& m) {
  const int w = m.width, h = m.height;
  std::vector<V3> n(size_t(w) * h, V3{0, 0, 0});
  auto P = [&](int x, int y) {
    const float* p = m.local_points + (size_t(y) * w + x) * 3;
    return V3{p[0], p[1], p[2]};
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const V3 c = P(x, y);
      // Neighbour offsets in order up, left, down, right; consecutive pairs are 90 deg apart.
      const bool has[4] = {y > 0, x > 0, y + 1 < h, x + 1 < w};
      V3 d[4] = {};
      if (has[0]) d[0] = sub(P(x, y - 1), c);
      if (has[1]) d[1] = sub(P(x - 1, y), c);
      if (has[2]) d[2] = sub(P(x, y + 1), c);
      if (has[3]) d[3] = sub(P(x + 1, y), c);
      V3 s{0, 0, 0};
      for (int k = 0; k < 4; ++k) {
        const int k2 = (k + 1) % 4;
        if (has[k] && has[k2]) s = add(s, cross(d[k], d[k2]));
      }
      const float len = std::sqrt(dot(s, s));
      if (len > 0 && std::isfinite(len)) n[size_t(y) * w + x] = {s.x / len, s.y / len, s.z / len};
    }
  }
  return n;
}

}  // namespace

std::vector<uint8_t> depth_normal_edge(const PointMapView& m, float rtol, float normal_tol_deg) {
  const int w = m.width, h = m.height;
  const std::vector<V3> normals = estimate_normals(m);
  const float cos_tol = std::cos(normal_tol_deg * 3.14159265358979f / 180.0f);
  std::vector<uint8_t> edge(size_t(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      const float depth = m.local_points[i * 3 + 2];
      float dmin = depth, dmax = depth, min_cos = 1.0f;
      const V3 nc = normals[i];
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= h) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= w) continue;
          const size_t j = size_t(yy) * w + xx;
          const float d = m.local_points[j * 3 + 2];
          dmin = std::min(dmin, d);
          dmax = std::max(dmax, d);
          min_cos = std::min(min_cos, dot(nc, normals[j]));
        }
      }
      const bool depth_jump = (dmax - dmin) / depth > rtol;
      const bool normal_jump = min_cos < cos_tol;
      edge[i] = depth_jump && normal_jump;
    }
  }
  return edge;
}

std::vector<uint8_t> keep_mask(const PointMapView& m, const FilterOptions& opt) {
  const size_t n = size_t(m.width) * m.height;
  std::vector<uint8_t> keep(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const float* p = m.local_points + i * 3;
    const bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
    keep[i] = finite && p[2] > 0 && sigmoid(m.conf_logits[i]) > opt.conf_threshold;
  }
  if (opt.edge_filter) {
    const std::vector<uint8_t> edge = depth_normal_edge(m, opt.edge_rtol, opt.normal_tol_deg);
    for (size_t i = 0; i < n; ++i) keep[i] = keep[i] && !edge[i];
  }
  return keep;
}

}  // namespace ffvo::map
