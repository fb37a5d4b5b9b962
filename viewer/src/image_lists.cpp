// A frame's input image as coloured cells: no texture objects, so both backends and the
// existing shader draw it (the image is small: a network input frame).
#include <algorithm>
#include <cmath>

#include "draw_lists.h"

namespace ffvo::viewer {

namespace {

std::array<uint8_t, 3> pixel(const FrameImage& im, int x, int y) {
  const uint8_t* p = im.rgb + (size_t(y) * size_t(im.width) + size_t(x)) * 3;
  return {{p[0], p[1], p[2]}};
}

Vec3 bilinear(const std::array<Vec3, 4>& c, double u, double v) {
  // corners: top-left, top-right, bottom-right, bottom-left; u right, v down
  const Vec3 top = c[0] + (c[1] - c[0]) * u, bottom = c[3] + (c[2] - c[3]) * u;
  return top + (bottom - top) * v;
}

Vertex vtx(Vec3 p, std::array<uint8_t, 3> col) {
  return {float(p.x), float(p.y), float(p.z), col[0], col[1], col[2], 255};
}

}  // namespace

void append_image_quad(const FrameImage& im, size_t max_cells, std::vector<Vertex>* out) {
  if (!im.rgb || im.width < 1 || im.height < 1) return;
  const int step = std::max(1, int((size_t(im.width) + max_cells - 1) / max_cells));
  for (int y = 0; y < im.height; y += step)
    for (int x = 0; x < im.width; x += step) {
      const double u0 = double(x) / im.width, u1 = double(std::min(im.width, x + step)) / im.width;
      const double v0 = double(y) / im.height, v1 = double(std::min(im.height, y + step)) / im.height;
      const auto col = pixel(im, x, y);
      const Vertex a = vtx(bilinear(im.corners, u0, v0), col), b = vtx(bilinear(im.corners, u1, v0), col),
                   c = vtx(bilinear(im.corners, u1, v1), col), d = vtx(bilinear(im.corners, u0, v1), col);
      out->insert(out->end(), {a, b, c, a, c, d});
    }
}

double append_image_inset(const FrameImage& im, const Camera& c, double inset_width, double margin,
                          std::vector<Vertex>* triangles) {
  if (!im.rgb || im.width < 1 || im.height < 1 || inset_width < 1) return c.height;
  const double scale = inset_width / im.width;
  const double w = inset_width, h = im.height * scale;
  const double x0 = c.width - margin - w, y0_top = c.height - margin - h;
  auto rect = [&](double xa, double ya_top, double xb, double yb_top, std::array<uint8_t, 3> col) {
    const float ya = float(c.height - ya_top), yb = float(c.height - yb_top);
    const Vertex a{float(xa), ya, 0, col[0], col[1], col[2], 255}, b{float(xb), ya, 0, col[0], col[1], col[2], 255},
        d{float(xb), yb, 0, col[0], col[1], col[2], 255}, e{float(xa), yb, 0, col[0], col[1], col[2], 255};
    triangles->insert(triangles->end(), {a, b, d, a, d, e});
  };
  const double bw = std::max(2.0, std::round(c.height / 360.0));
  rect(x0 - bw, y0_top - bw, x0 + w + bw, y0_top + h + bw, im.border);
  // Pixels of the inset, each the image pixel under it (nearest): no blur, exact colours.
  const int step = std::max(1, int(std::floor(1.0 / scale)));
  for (int y = 0; y < im.height; y += step)
    for (int x = 0; x < im.width; x += step)
      rect(x0 + x * scale, y0_top + y * scale, x0 + std::min(im.width, x + step) * scale,
           y0_top + std::min(im.height, y + step) * scale, pixel(im, x, y));
  return y0_top - bw;
}

}  // namespace ffvo::viewer
