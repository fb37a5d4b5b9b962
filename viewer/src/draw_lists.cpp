#include "draw_lists.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ffvo/model/font5x7.h"
#include "ffvo/viewer/framing.h"

namespace ffvo::viewer {

namespace {

Vertex vtx(Vec3 p, std::array<uint8_t, 3> c, uint8_t a = 255) {
  return {float(p.x), float(p.y), float(p.z), c[0], c[1], c[2], a};
}

void line(std::vector<Vertex>* v, Vec3 a, Vec3 b, std::array<uint8_t, 3> c) {
  v->push_back(vtx(a, c));
  v->push_back(vtx(b, c));
}

Vec3 pose_at(const TrajectoryView& t, size_t i) {
  return {t.positions[i * 3], t.positions[i * 3 + 1], t.positions[i * 3 + 2]};
}

// Ground-plane axes: for an orthographic view the image's right and north (rows 0 and 1 of the
// view matrix), otherwise world x / y made perpendicular to up.
void ground_axes(const Camera& c, Vec3 up, Vec3* e1, Vec3* e2) {
  if (c.orthographic) {
    *e1 = {c.view[0], c.view[4], c.view[8]};
    *e2 = {c.view[1], c.view[5], c.view[9]};
    return;
  }
  Vec3 a = Vec3{1, 0, 0} - up * up.x;
  if (norm(a) < 0.3) a = Vec3{0, 1, 0} - up * up.y;
  *e1 = normalized(a);
  *e2 = cross(up, *e1);
}

std::array<uint8_t, 3> lighter(std::array<uint8_t, 3> c) {
  return {{uint8_t((c[0] + 255) / 2), uint8_t((c[1] + 255) / 2), uint8_t((c[2] + 255) / 2)}};
}

}  // namespace

double nice_floor(double x) {
  if (!(x > 0)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double m = x / p;
  return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

void build_world_lists(const Scene& s, const Camera& c, const RenderOptions& opt,
                       double ground_height, DrawLists* out) {
  const Vec3 up = normalized(s.up);
  Vec3 e1, e2;
  ground_axes(c, up, &e1, &e2);
  // Content extent on the ground plane (percentile bounds: stray points do not blow up the grid).
  const Bounds1 g1 = robust_bounds(s, e1), g2 = robust_bounds(s, e2);
  double lo1 = g1.lo, hi1 = g1.hi, lo2 = g2.lo, hi2 = g2.hi;
  if (c.orthographic) {  // the grid covers the whole image
    const double hw = 0.5 * c.width * c.metres_per_pixel, hh = 0.5 * c.height * c.metres_per_pixel;
    lo1 = dot(c.centre, e1) - hw, hi1 = dot(c.centre, e1) + hw;
    lo2 = dot(c.centre, e2) - hh, hi2 = dot(c.centre, e2) + hh;
  }
  const double extent = std::max({hi1 - lo1, hi2 - lo2, 1e-9});

  if (opt.show_grid) {
    const double spacing =
        c.orthographic ? nice_floor(std::max(80.0 * c.metres_per_pixel, extent / 200)) : nice_floor(extent / 15);
    const std::array<uint8_t, 3> col{{52, 54, 64}};
    const Vec3 g = up * ground_height;
    const double a1 = std::floor(lo1 / spacing) * spacing, b1 = std::ceil(hi1 / spacing) * spacing;
    const double a2 = std::floor(lo2 / spacing) * spacing, b2 = std::ceil(hi2 / spacing) * spacing;
    for (double u = a1; u <= b1 + 1e-9 * spacing; u += spacing)
      line(&out->grid, g + e1 * u + e2 * a2, g + e1 * u + e2 * b2, col);
    for (double v = a2; v <= b2 + 1e-9 * spacing; v += spacing)
      line(&out->grid, g + e1 * a1 + e2 * v, g + e1 * b1 + e2 * v, col);
  }

  for (const Segment& g : s.segments) line(&out->segments, g.a, g.b, g.rgb);
  if (s.image.rgb) append_image_quad(s.image, 256, &out->image);

  if (opt.show_trajectories) {
    for (const TrajectoryView& t : s.trajectories)
      for (size_t i = 1; i < t.count; ++i) line(&out->trajectory, pose_at(t, i - 1), pose_at(t, i), t.rgb);
  }

  if (opt.show_frustums && opt.show_trajectories) {  // frustums belong to their trajectory
    for (const TrajectoryView& t : s.trajectories) {
      if (!t.rotations || t.count == 0) continue;
      const size_t every = opt.frustum_every ? opt.frustum_every : std::max<size_t>(1, t.count / 40);
      // Sized to the view (a thirtieth of what the image height covers at its focus), and never
      // longer than half the path between two drawn frustums, so they cannot run off-screen.
      double size = opt.frustum_size;
      if (!(size > 0)) {
        size = c.orthographic ? 14.0 * c.metres_per_pixel * std::max(1, c.height / 720)
               : c.span > 0   ? c.span / 30
                              : extent / 40;
        double path = 0;
        for (size_t i = 1; i < t.count; ++i) path += norm(pose_at(t, i) - pose_at(t, i - 1));
        const double spacing = path / double(t.count) * double(every);
        if (spacing > 0 && t.count > 1) size = std::min(size, 0.5 * spacing);
      }
      const std::array<uint8_t, 3> col = lighter(t.rgb);
      for (size_t i = 0; i < t.count; i += every) {
        const double* r = t.rotations + i * 9;
        const Vec3 o = pose_at(t, i);
        // Corners of the image plane at depth `size`: x right, y down, z forward (OpenCV).
        Vec3 corner[4];
        const double cx[4] = {-0.8, 0.8, 0.8, -0.8}, cy[4] = {-0.45, -0.45, 0.45, 0.45};
        for (int k = 0; k < 4; ++k) {
          const double lx = cx[k] * size, ly = cy[k] * size, lz = size;
          corner[k] = o + Vec3{r[0] * lx + r[1] * ly + r[2] * lz, r[3] * lx + r[4] * ly + r[5] * lz,
                               r[6] * lx + r[7] * ly + r[8] * lz};
        }
        for (int k = 0; k < 4; ++k) {
          line(&out->frustums, o, corner[k], col);
          line(&out->frustums, corner[k], corner[(k + 1) % 4], col);
        }
      }
    }
  }
}

namespace {

// Text in pixel coordinates: (x, y_top) is the top-left corner, measured from the image's top.
class TextWriter {
 public:
  TextWriter(DrawLists* out, int image_height, float cell) : out_(out), h_(image_height), cell_(cell) {}
  // Returns the width in pixels.
  double write(double x, double y_top, const std::string& text, std::array<uint8_t, 3> col) {
    for (size_t k = 0; k < text.size(); ++k) {
      const uint8_t* g = model::glyph5x7(text[k]);
      if (!g) g = model::glyph5x7('?') ? model::glyph5x7('?') : model::glyph5x7(' ');
      for (int row = 0; row < 7; ++row)
        for (int colm = 0; colm < 5; ++colm)
          if (g && (g[row] >> (4 - colm)) & 1) {
            const double px = x + (k * 6 + colm + 0.5) * cell_;
            const double py = h_ - (y_top + (row + 0.5) * cell_);
            out_->ui_text.push_back({float(px), float(py), 0, col[0], col[1], col[2], 255});
          }
    }
    return text.size() * 6 * cell_;
  }
  double line_height() const { return 10 * cell_; }

 private:
  DrawLists* out_;
  int h_;
  float cell_;
};

void rect(DrawLists* out, int image_h, double x0, double y0_top, double x1, double y1_top,
          std::array<uint8_t, 3> c, uint8_t alpha = 255) {
  const float ya = float(image_h - y0_top), yb = float(image_h - y1_top);
  const Vertex a{float(x0), ya, 0, c[0], c[1], c[2], alpha}, b{float(x1), ya, 0, c[0], c[1], c[2], alpha},
      d{float(x1), yb, 0, c[0], c[1], c[2], alpha}, e{float(x0), yb, 0, c[0], c[1], c[2], alpha};
  out->ui_triangles.insert(out->ui_triangles.end(), {a, b, d, a, d, e});
}

// Metres only on a metric run; a monocular run's lengths are in its own arbitrary units.
std::string format_length(double length, bool metric) {
  char buf[48];
  if (!metric)
    std::snprintf(buf, sizeof buf, "%g units", length);
  else if (length >= 1000)
    std::snprintf(buf, sizeof buf, "%g km", length / 1000);
  else
    std::snprintf(buf, sizeof buf, "%g m", length);
  return buf;
}

std::string format_count(size_t n) {
  char buf[32];
  if (n >= 1000000)
    std::snprintf(buf, sizeof buf, "%.1fM", n / 1e6);
  else if (n >= 1000)
    std::snprintf(buf, sizeof buf, "%.1fk", n / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%zu", n);
  return buf;
}

}  // namespace

void build_overlay(const Scene& s, const Camera& c, const RenderOptions& opt,
                   const RenderStats& stats, const ColourRange& range, DrawLists* out) {
  const int ui = std::max(1, int(std::lround(c.height / 720.0)));
  out->text_cell = float(2 * ui);
  TextWriter text(out, c.height, out->text_cell);
  const std::array<uint8_t, 3> white{{235, 235, 235}}, grey{{170, 170, 180}};
  const double margin = 16.0 * ui;

  if (opt.show_scale_bar && c.orthographic && c.metres_per_pixel > 0) {
    const double metres = nice_floor(c.width / 6.0 * c.metres_per_pixel);
    const double px = metres / c.metres_per_pixel;
    const double x0 = margin, y_bar = c.height - margin - 6.0 * ui;
    rect(out, c.height, x0 - 6 * ui, y_bar - 24.0 * ui, x0 + px + 6 * ui, y_bar + 10.0 * ui, {{0, 0, 0}}, 150);
    rect(out, c.height, x0, y_bar, x0 + px, y_bar + 4.0 * ui, white);
    rect(out, c.height, x0, y_bar - 6.0 * ui, x0 + 2.0 * ui, y_bar + 4.0 * ui, white);
    rect(out, c.height, x0 + px - 2.0 * ui, y_bar - 6.0 * ui, x0 + px, y_bar + 4.0 * ui, white);
    text.write(x0 + 6.0 * ui, y_bar - 20.0 * ui, format_length(metres, opt.metric), white);
  }

  if (!opt.show_legend) return;
  double inset_top = c.height;
  if (s.image.rgb) {
    inset_top = append_image_inset(s.image, c, std::min(c.width / 4.0, 3.0 * ui * s.image.width), margin,
                                   &out->ui_triangles);
    if (!s.image.label.empty())
      text.write(c.width - margin - s.image.label.size() * 6 * out->text_cell, inset_top - text.line_height(),
                 s.image.label, s.image.border);
  }
  if (!s.notes.empty()) {  // top right, right-aligned, on a dark band; as many as fit above the inset
    size_t widest = 0, fit = s.notes.size();
    const size_t room = size_t(std::max(0.0, (inset_top - text.line_height() - 2 * margin) / text.line_height()));
    fit = std::min(fit, room);
    for (size_t i = 0; i < fit; ++i) widest = std::max(widest, s.notes[i].text.size());
    const double w = widest * 6 * out->text_cell, x = c.width - margin - w;
    if (fit) rect(out, c.height, x - 6 * ui, margin - 6 * ui, c.width - margin + 6 * ui,
                  margin + fit * text.line_height(), {{0, 0, 0}}, 150);
    for (size_t i = 0; i < fit; ++i) {
      // The last line that fits says how many did not.
      const bool cut = i + 1 == fit && fit < s.notes.size();
      const std::string t = cut ? "... " + std::to_string(s.notes.size() - fit + 1) + " MORE" : s.notes[i].text;
      text.write(c.width - margin - t.size() * 6 * out->text_cell, margin + i * text.line_height(), t,
                 cut ? grey : s.notes[i].rgb);
    }
  }
  double y = margin;
  std::string mode = std::string("COLOUR: ") + colour_mode_name(opt.colour);
  for (char& ch : mode) ch = char(std::toupper(static_cast<unsigned char>(ch)));
  if (opt.show_points && stats.points_total) {
    text.write(margin, y, mode, white);
    y += text.line_height();
    if (opt.colour != ColourMode::kRgb && opt.colour != ColourMode::kMono && opt.colour != ColourMode::kChunk) {
      const double w = 160.0 * ui, h = 8.0 * ui;
      for (int i = 0; i < 64; ++i)
        rect(out, c.height, margin + w * i / 64, y, margin + w * (i + 1) / 64, y + h, ramp_colour(i / 63.0));
      char lo[48], hi[48];
      if (opt.colour == ColourMode::kFrame) {  // frame indices are integers
        std::snprintf(lo, sizeof lo, "FRAME %.0f", range.lo);
        std::snprintf(hi, sizeof hi, "%.0f", range.hi);
      } else {
        std::snprintf(lo, sizeof lo, "%.3g", range.lo);
        std::snprintf(hi, sizeof hi, "%.3g %s", range.hi,
                      range.unit == "m" && !opt.metric ? "units" : range.unit.c_str());
      }
      text.write(margin + w + 8.0 * ui, y, std::string(lo) + " TO " + hi, grey);
      y += text.line_height();
    }
    if (stats.lod) {  // an octree: the drawn nodes' points of all the tree's
      text.write(margin, y,
                 "LOD: " + format_count(stats.points_drawn) + " OF " + format_count(stats.points_total) +
                     " POINTS, " + std::to_string(stats.nodes_drawn) + " NODES",
                 {{255, 210, 90}});
    } else if (stats.points_drawn < stats.points_total) {
      const size_t every = (stats.points_total + stats.points_drawn - 1) / std::max<size_t>(1, stats.points_drawn);
      text.write(margin, y,
                 "LOD: EVERY " + std::to_string(every) + " POINTS, " + format_count(stats.points_drawn) +
                     " OF " + format_count(stats.points_total),
                 {{255, 210, 90}});
    } else {
      text.write(margin, y, format_count(stats.points_total) + " POINTS", grey);
    }
    y += text.line_height();
  }
  for (const Segment& g : s.segments) line(&out->segments, g.a, g.b, g.rgb);
  if (s.image.rgb) append_image_quad(s.image, 256, &out->image);

  if (opt.show_trajectories) {
    for (const TrajectoryView& t : s.trajectories) {
      if (t.label.empty()) continue;
      rect(out, c.height, margin, y + 2.0 * ui, margin + 24.0 * ui, y + 6.0 * ui, t.rgb);
      text.write(margin + 32.0 * ui, y, t.label, white);
      y += text.line_height();
    }
  }
}

}  // namespace ffvo::viewer
