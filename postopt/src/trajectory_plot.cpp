// Rasterizes polylines into an RGB buffer, written by the product's PNG module.
#include "ffvo/postopt/trajectory_plot.h"

#include "ffvo/postopt/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ffvo/model/font5x7.h"
#include "ffvo/model/image_io.h"
#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

struct Canvas {
  int w, h;
  std::vector<uint8_t> rgb;
  Canvas(int w_, int h_) : w(w_), h(h_), rgb(size_t(w_) * size_t(h_) * 3, 255) {}
  // Blends colour c with coverage a in [0,1].
  void blend(int x, int y, const uint8_t c[3], double a) {
    if (x < 0 || y < 0 || x >= w || y >= h || a <= 0) return;
    a = std::min(a, 1.0);
    uint8_t* p = &rgb[(size_t(y) * size_t(w) + size_t(x)) * 3];
    for (int k = 0; k < 3; ++k) p[k] = uint8_t(std::lround(p[k] * (1 - a) + c[k] * a));
  }
  // A thick anti-aliased segment into a coverage mask (max, so that the joints of one polyline
  // are not painted twice); composite() then blends the whole polyline at once.
  void line(std::vector<float>& mask, Eigen::Vector2d a, Eigen::Vector2d b, double width) const {
    double r = 0.5 * width;
    int x0 = std::max(0, int(std::floor(std::min(a.x(), b.x()) - r - 1)));
    int x1 = std::min(w - 1, int(std::ceil(std::max(a.x(), b.x()) + r + 1)));
    int y0 = std::max(0, int(std::floor(std::min(a.y(), b.y()) - r - 1)));
    int y1 = std::min(h - 1, int(std::ceil(std::max(a.y(), b.y()) + r + 1)));
    Eigen::Vector2d d = b - a;
    double len2 = d.squaredNorm();
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        Eigen::Vector2d p(x + 0.5, y + 0.5);
        double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
        double cov = std::clamp(r + 0.5 - (a + t * d - p).norm(), 0.0, 1.0);
        float& m = mask[size_t(y) * size_t(w) + size_t(x)];
        m = std::max(m, float(cov));
      }
  }
  void composite(const std::vector<float>& mask, const uint8_t c[3]) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) blend(x, y, c, mask[size_t(y) * size_t(w) + size_t(x)]);
  }
  void polyline(const std::vector<Eigen::Vector2d>& px, const uint8_t c[3], double width) {
    std::vector<float> mask(size_t(w) * size_t(h), 0.f);
    for (size_t i = 1; i < px.size(); ++i)
      if (px[i - 1].allFinite() && px[i].allFinite()) line(mask, px[i - 1], px[i], width);
    composite(mask, c);
  }
  void rect(int x0, int y0, int x1, int y1, const uint8_t c[3]) {
    for (int y = std::max(0, y0); y <= std::min(h - 1, y1); ++y)
      for (int x = std::max(0, x0); x <= std::min(w - 1, x1); ++x) blend(x, y, c, 1.0);
  }
};

// The product's 5x7 font (the viewer's), each font pixel a scale x scale square.
void text(Canvas& cv, int x, int y, const std::string& s, int scale, const uint8_t c[3]) {
  using model::kGlyphHeight;
  using model::kGlyphWidth;
  for (char ch : s) {
    if (const uint8_t* g = model::glyph5x7(ch))
      for (int r = 0; r < kGlyphHeight; ++r)
        for (int k = 0; k < kGlyphWidth; ++k)
          if ((g[r] >> (kGlyphWidth - 1 - k)) & 1)
            cv.rect(x + k * scale, y + r * scale, x + (k + 1) * scale - 1, y + (r + 1) * scale - 1, c);
    x += (kGlyphWidth + 1) * scale;
  }
}

double nice_step(double span) {  // 1, 2 or 5 x 10^k, about a fifth of the span
  double raw = span / 5, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

}  // namespace

PlotPlane parse_plot_plane(const std::string& s) {
  if (s == "auto") return PlotPlane::kAuto;
  if (s == "xy") return PlotPlane::kXY;
  if (s == "xz") return PlotPlane::kXZ;
  if (s == "yz") return PlotPlane::kYZ;
  throw Error("unknown plot plane '" + s + "' (expected auto, xy, xz or yz)");
}

std::vector<Eigen::Vector2d> project_top_down(const Trajectory& t, PlotPlane plane, const Trajectory* ref) {
  int a = 0, b = 2;
  if (plane == PlotPlane::kXY) b = 1;
  if (plane == PlotPlane::kYZ) a = 1;
  if (plane == PlotPlane::kAuto) {
    const Trajectory& r = ref ? *ref : t;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (size_t i = 0; i < r.size(); ++i) {
      lo = lo.cwiseMin(r.position(i));
      hi = hi.cwiseMax(r.position(i));
    }
    Eigen::Vector3d ext = hi - lo;
    int smallest = 0;
    for (int k = 1; k < 3; ++k)
      if (ext[k] < ext[smallest]) smallest = k;
    a = smallest == 0 ? 1 : 0;
    b = smallest == 2 ? 1 : 2;
  }
  std::vector<Eigen::Vector2d> out;
  out.reserve(t.size());
  for (size_t i = 0; i < t.size(); ++i) out.emplace_back(t.position(i)[a], t.position(i)[b]);
  return out;
}

void write_trajectory_plot(const std::string& path, const std::vector<PlotSeries>& series, int size) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (const auto& s : series)
    for (const auto& p : s.xy)
      if (p.allFinite()) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
  if (!(lo.x() <= hi.x())) throw file_error(path, "nothing to plot (no finite positions)");
  if (size < 64 || size > 8192) throw file_error(path, "plot size must be 64..8192 pixels");
  double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-6});
  const double margin = 0.06 * size;
  const double scale = (size - 2 * margin) / span;
  Eigen::Vector2d centre = 0.5 * (lo + hi);
  auto to_px = [&](const Eigen::Vector2d& p) {  // y up on the page
    return Eigen::Vector2d(size / 2.0 + (p.x() - centre.x()) * scale, size / 2.0 - (p.y() - centre.y()) * scale);
  };
  Canvas cv(size, size);
  const uint8_t grid[3] = {232, 232, 232}, black[3] = {0, 0, 0};
  double step = nice_step(span);
  for (double gx = std::floor((centre.x() - span) / step) * step; gx <= centre.x() + span; gx += step) {
    double x = to_px({gx, 0}).x();
    cv.polyline({{x, 0}, {x, double(size)}}, grid, 1.0);
  }
  for (double gy = std::floor((centre.y() - span) / step) * step; gy <= centre.y() + span; gy += step) {
    double y = to_px({0, gy}).y();
    cv.polyline({{0, y}, {double(size), y}}, grid, 1.0);
  }
  for (const auto& s : series) {
    const uint8_t c[3] = {s.r, s.g, s.b};
    std::vector<Eigen::Vector2d> px;
    px.reserve(s.xy.size());
    for (const auto& p : s.xy) px.push_back(p.allFinite() ? to_px(p) : p);
    cv.polyline(px, c, s.width_px);
    if (!s.xy.empty() && s.xy[0].allFinite()) {  // start marker: a small square
      Eigen::Vector2d p = to_px(s.xy[0]);
      cv.rect(int(p.x()) - 4, int(p.y()) - 4, int(p.x()) + 4, int(p.y()) + 4, black);
    }
  }
  // Scale bar, bottom left: one grid step, labelled.
  int bar = int(std::lround(step * scale)), x0 = int(margin), y0 = size - int(margin / 2);
  cv.rect(x0, y0, x0 + bar, y0 + 2, black);
  char label[32];
  if (step >= 1000) std::snprintf(label, sizeof label, "%gkm", step / 1000);
  else std::snprintf(label, sizeof label, "%gm", step);
  text(cv, x0 + bar + 8, y0 - 10, label, 2, black);

  model::write_png_rgb8(path, size, size, cv.rgb.data());
}

void write_postopt_plot(const std::string& path, const Trajectory& gt, const Trajectory& odometry,
                        const Trajectory& optimized) {
  auto aligned = [&](const Trajectory& t) { return apply_alignment(t, alignment_transform(t, gt, Alignment::kSim3)); };
  std::vector<PlotSeries> s(3);
  s[0].xy = project_top_down(gt, PlotPlane::kAuto, &gt);
  s[0].r = s[0].g = s[0].b = 150;
  s[0].width_px = 4;
  s[1].xy = project_top_down(aligned(odometry), PlotPlane::kAuto, &gt);
  s[1].r = 230; s[1].g = 80; s[1].b = 40; s[1].width_px = 1.6;
  s[2].xy = project_top_down(aligned(optimized), PlotPlane::kAuto, &gt);
  s[2].r = 30; s[2].g = 90; s[2].b = 230; s[2].width_px = 1.6;
  write_trajectory_plot(path, s);
}

}  // namespace ffvo::postopt
