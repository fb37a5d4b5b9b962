#include "ffvo/synth/textures.h"

#include <algorithm>
#include <cmath>

#include "ffvo/synth/rng.h"

namespace ffvo::synth {

namespace {

struct Rgb { double r, g, b; };

Rgb scale(Rgb c, double s) { return {c.r * s, c.g * s, c.b * s}; }
Rgb mix(Rgb a, Rgb b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

// A float RGB image, row 0 = texture coordinate t = 0 (the bottom of a facade).
struct Canvas {
  int w, h;
  std::vector<Rgb> px;
  Canvas(int w_, int h_, Rgb fill) : w(w_), h(h_), px(size_t(w_) * size_t(h_), fill) {}
  Rgb& at(int x, int y) { return px[size_t(((y % h) + h) % h) * size_t(w) + size_t(((x % w) + w) % w)]; }
  void rect(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) at(x, y) = c;
  }
  void rect_scale(int x0, int y0, int x1, int y1, double s) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) at(x, y) = scale(at(x, y), s);
  }
  gl::TextureImage to_texture() const {
    gl::TextureImage t;
    t.width = w;
    t.height = h;
    t.rgba.resize(size_t(w) * size_t(h) * 4);
    for (size_t i = 0; i < px.size(); ++i) {
      auto q = [](double v) { return uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
      t.rgba[4 * i + 0] = q(px[i].r);
      t.rgba[4 * i + 1] = q(px[i].g);
      t.rgba[4 * i + 2] = q(px[i].b);
      t.rgba[4 * i + 3] = 255;
    }
    return t;
  }
};

// Tileable value noise: lattice values hashed from (seed, i mod period, j mod period).
class Noise {
 public:
  explicit Noise(uint64_t seed) : seed_(seed) {}
  double lattice(int i, int j, int period) const {
    i = ((i % period) + period) % period;
    j = ((j % period) + period) % period;
    return double(hash_ints(seed_, uint64_t(i), uint64_t(j), uint64_t(period)) >> 11) *
           (1.0 / 9007199254740992.0);
  }
  // x, y in [0, 1) over the tile; `period` lattice cells across the tile.
  double value(double x, double y, int period) const {
    double fx = x * period, fy = y * period;
    int i = int(std::floor(fx)), j = int(std::floor(fy));
    double tx = fx - i, ty = fy - j;
    tx = tx * tx * (3 - 2 * tx);
    ty = ty * ty * (3 - 2 * ty);
    double a = lattice(i, j, period), b = lattice(i + 1, j, period);
    double c = lattice(i, j + 1, period), d = lattice(i + 1, j + 1, period);
    return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
  }
  // Octaves from `period` doubling; result roughly in [0, 1].
  double fbm(double x, double y, int period, int octaves) const {
    double s = 0, amp = 0.5, norm = 0;
    for (int k = 0; k < octaves; ++k) {
      s += amp * value(x, y, period << k);
      norm += amp;
      amp *= 0.5;
    }
    return s / norm;
  }
  double white(int x, int y) const {
    return double(hash_ints(seed_ ^ 0xabcdefULL, uint64_t(x), uint64_t(y)) >> 11) *
           (1.0 / 9007199254740992.0);
  }

 private:
  uint64_t seed_;
};

// Colour palettes: the train and test splits draw from disjoint sets.
struct Palette {
  std::vector<Rgb> plaster, brick, concrete, trim, grass, asphalt;
};

Palette palette(Split split) {
  Palette p;
  if (split == Split::kTrain) {
    p.plaster = {{0.86, 0.80, 0.68}, {0.92, 0.88, 0.78}, {0.75, 0.75, 0.74}, {0.85, 0.66, 0.56},
                 {0.90, 0.84, 0.58}, {0.66, 0.72, 0.78}, {0.80, 0.70, 0.60}};
    p.brick = {{0.55, 0.25, 0.18}, {0.62, 0.33, 0.22}, {0.48, 0.22, 0.17}};
    p.concrete = {{0.62, 0.62, 0.60}, {0.70, 0.68, 0.64}, {0.52, 0.53, 0.55}};
    p.trim = {{0.95, 0.95, 0.93}, {0.25, 0.22, 0.20}, {0.55, 0.35, 0.25}};
    p.grass = {{0.30, 0.45, 0.18}, {0.36, 0.48, 0.22}};
    p.asphalt = {{0.36, 0.36, 0.37}, {0.30, 0.30, 0.31}, {0.42, 0.41, 0.40}};
  } else {
    p.plaster = {{0.70, 0.80, 0.66}, {0.78, 0.72, 0.84}, {0.80, 0.62, 0.30}, {0.97, 0.97, 0.95},
                 {0.76, 0.45, 0.33}, {0.55, 0.68, 0.66}};
    p.brick = {{0.78, 0.66, 0.42}, {0.38, 0.26, 0.20}, {0.60, 0.46, 0.38}};
    p.concrete = {{0.58, 0.56, 0.50}, {0.45, 0.47, 0.50}};
    p.trim = {{0.20, 0.30, 0.25}, {0.85, 0.82, 0.70}};
    p.grass = {{0.40, 0.44, 0.20}, {0.24, 0.40, 0.22}};
    p.asphalt = {{0.27, 0.28, 0.30}, {0.40, 0.39, 0.36}};
  }
  return p;
}

template <typename T>
const T& pick(Rng& rng, const std::vector<T>& v) { return v[size_t(rng.range(0, int(v.size()) - 1))]; }

Rgb jitter(Rng& rng, Rgb c, double amount) {
  return {c.r * rng.uniform(1 - amount, 1 + amount), c.g * rng.uniform(1 - amount, 1 + amount),
          c.b * rng.uniform(1 - amount, 1 + amount)};
}

// Noise-modulated fill: base * (1 + a_lo*(fbm-0.5) + a_hi*(white-0.5)).
void fill_noisy(Canvas& c, const Noise& n, Rgb base, int period, double a_lo, double a_hi) {
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      double u = (x + 0.5) / c.w, v = (y + 0.5) / c.h;
      double s = 1 + a_lo * (n.fbm(u, v, period, 4) - 0.5) * 2 + a_hi * (n.white(x, y) - 0.5) * 2;
      c.at(x, y) = scale(base, s);
    }
}

Canvas asphalt(Rng& rng, const Palette& p) {
  Noise n(rng.next());
  Canvas c(256, 256, {0, 0, 0});
  Rgb base = jitter(rng, pick(rng, p.asphalt), 0.05);
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      double u = (x + 0.5) / c.w, v = (y + 0.5) / c.h;
      double lo = n.fbm(u, v, 4, 3);
      double grain = n.white(x, y);
      double s = 1 + 0.25 * (lo - 0.5) + 0.35 * (grain - 0.5);
      if (grain > 0.97) s += 0.35;                          // light aggregate stones
      if (n.fbm(u + 0.37, v + 0.11, 2, 3) > 0.7) s *= 0.86;  // tar patches
      c.at(x, y) = scale(base, s);
    }
  // A few thin cracks: random walks of darker texels.
  for (int k = 0; k < 6; ++k) {
    double x = rng.uniform(0, 256), y = rng.uniform(0, 256), a = rng.uniform(0, 6.283);
    for (int s = 0; s < 120; ++s) {
      c.at(int(x), int(y)) = scale(c.at(int(x), int(y)), 0.55);
      a += rng.uniform(-0.5, 0.5);
      x += std::cos(a);
      y += std::sin(a);
    }
  }
  return c;
}

Canvas paint(Rng& rng) {
  Noise n(rng.next());
  Canvas c(64, 64, {0.92, 0.92, 0.9});
  fill_noisy(c, n, {0.93, 0.93, 0.91}, 4, 0.12, 0.08);
  return c;
}

// Square tiles with dark joints; `tiles` across the texture.
Canvas tiles(Rng& rng, Rgb base, int tiles_across, double joint_dark, double per_tile) {
  Noise n(rng.next());
  Canvas c(256, 256, base);
  fill_noisy(c, n, base, 8, 0.15, 0.12);
  int cell = 256 / tiles_across;
  for (int ty = 0; ty < tiles_across; ++ty)
    for (int tx = 0; tx < tiles_across; ++tx) {
      c.rect_scale(tx * cell, ty * cell, (tx + 1) * cell, (ty + 1) * cell,
                   1 + per_tile * (rng.uniform() - 0.5) * 2);
      c.rect_scale(tx * cell, ty * cell, (tx + 1) * cell, ty * cell + 2, joint_dark);
      c.rect_scale(tx * cell, ty * cell, tx * cell + 2, (ty + 1) * cell, joint_dark);
    }
  return c;
}

Canvas grass(Rng& rng, const Palette& p) {
  Noise n(rng.next());
  Canvas c(256, 256, {0, 0, 0});
  Rgb base = jitter(rng, pick(rng, p.grass), 0.08);
  Rgb dry = {0.55, 0.50, 0.30};
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      double u = (x + 0.5) / c.w, v = (y + 0.5) / c.h;
      double dryness = std::clamp((n.fbm(u, v, 3, 3) - 0.45) * 3, 0.0, 1.0);
      double s = 0.7 + 0.6 * n.white(x, y) + 0.3 * (n.fbm(u, v, 16, 3) - 0.5);
      c.at(x, y) = scale(mix(base, dry, 0.6 * dryness), s);
    }
  return c;
}

Canvas gravel(Rng& rng) {
  Noise n(rng.next());
  Canvas c(256, 256, {0, 0, 0});
  Rgb base = jitter(rng, {0.55, 0.50, 0.44}, 0.08);
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      double u = (x + 0.5) / c.w, v = (y + 0.5) / c.h;
      double s = 0.65 + 0.5 * n.value(u, v, 96) + 0.2 * n.white(x, y) + 0.2 * (n.fbm(u, v, 4, 3) - 0.5);
      c.at(x, y) = scale(base, s);
    }
  return c;
}

Canvas bricks(Rng& rng, Rgb brick, Rgb mortar, int w, int h, int courses, int per_course) {
  Noise n(rng.next());
  Canvas c(w, h, mortar);
  fill_noisy(c, n, mortar, 8, 0.1, 0.1);
  int bh = h / courses, bw = w / per_course;
  for (int row = 0; row < courses; ++row) {
    int off = (row % 2) ? bw / 2 : 0;
    for (int k = 0; k <= per_course; ++k) {
      Rgb b = jitter(rng, brick, 0.12);
      int x0 = k * bw + off - bw, y0 = row * bh;
      for (int y = y0 + 1; y < y0 + bh; ++y)
        for (int x = x0 + 1; x < x0 + bw; ++x)
          c.at(x, y) = scale(b, 0.85 + 0.3 * n.white(x, y));
    }
  }
  return c;
}

// Glass: dark, bluish, with a vertical sky-reflection gradient and a random sheen.
void glass(Canvas& c, Rng& rng, int x0, int y0, int x1, int y1) {
  Rgb dark = jitter(rng, {0.12, 0.16, 0.22}, 0.3);
  Rgb sky = jitter(rng, {0.45, 0.55, 0.65}, 0.15);
  double sheen = rng.uniform(0.0, 0.6);
  bool curtain = rng.chance(0.35);
  Rgb curtain_col = jitter(rng, {0.8, 0.75, 0.65}, 0.2);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      double t = double(y - y0) / std::max(1, y1 - y0 - 1);
      Rgb g = mix(dark, sky, sheen * t);
      if (curtain && t > 0.55) g = mix(g, curtain_col, 0.7);
      c.at(x, y) = g;
    }
}

// A facade tile: 4 window modules by 4 floors, 64x64 texels each.
Canvas facade(Rng& rng, const Palette& p, int style) {
  Noise n(rng.next());
  Rgb wall;
  Canvas c(256, 256, {0, 0, 0});
  if (style == 1 || style == 5) {
    c = bricks(rng, jitter(rng, pick(rng, p.brick), 0.06), {0.7, 0.68, 0.64}, 256, 256, 48, 12);
  } else {
    wall = jitter(rng, (style == 3 || style == 7) ? pick(rng, p.concrete) : pick(rng, p.plaster), 0.05);
    fill_noisy(c, n, wall, 8, 0.12, 0.06);
  }
  Rgb trim = pick(rng, p.trim);
  if (style == 2 || style == 6) {
    // Curtain wall: glass panes in a mullion grid, a spandrel band per floor.
    Rgb mullion = jitter(rng, {0.5, 0.52, 0.55}, 0.2);
    c.rect(0, 0, 256, 256, mullion);
    int panes = rng.range(2, 3);
    for (int f = 0; f < 4; ++f)
      for (int m = 0; m < 4 * panes; ++m) {
        int pw = 256 / (4 * panes);
        glass(c, rng, m * pw + 2, f * 64 + 14, (m + 1) * pw - 1, f * 64 + 62);
      }
    return c;
  }
  // Punched windows with frames, sills and sometimes shutters or balconies.
  int ww = rng.range(24, 40), wh = rng.range(28, 40), sill = rng.range(12, 20);
  bool shutters = style != 3 && rng.chance(0.3);
  Rgb shutter = jitter(rng, {0.3, 0.45, 0.35}, 0.3);
  for (int f = 0; f < 4; ++f)
    for (int m = 0; m < 4; ++m) {
      int x0 = m * 64 + (64 - ww) / 2, y0 = f * 64 + sill;
      c.rect(x0 - 2, y0 - 2, x0 + ww + 2, y0 + wh + 2, trim);
      glass(c, rng, x0, y0, x0 + ww, y0 + wh);
      c.rect(x0 + ww / 2 - 1, y0, x0 + ww / 2 + 1, y0 + wh, trim);  // mullion
      c.rect(x0 - 4, y0 - 5, x0 + ww + 4, y0 - 2, scale(trim, 0.8));  // sill
      if (shutters) {
        c.rect(x0 - 12, y0, x0 - 3, y0 + wh, shutter);
        c.rect(x0 + ww + 3, y0, x0 + ww + 12, y0 + wh, shutter);
      }
    }
  // Floor bands and dirt streaks.
  if (style == 3 || style == 7 || rng.chance(0.4))
    for (int f = 0; f < 4; ++f) c.rect_scale(0, f * 64, 256, f * 64 + 4, 0.8);
  for (int x = 0; x < 256; ++x) {
    double streak = n.value((x + 0.5) / 256, 0.3, 64);
    for (int y = 0; y < 256; ++y) c.at(x, y) = scale(c.at(x, y), 1 - 0.12 * streak * streak);
  }
  return c;
}

Canvas concrete_wall(Rng& rng, const Palette& p) {
  Noise n(rng.next());
  Rgb base = jitter(rng, pick(rng, p.concrete), 0.05);
  Canvas c(256, 256, base);
  fill_noisy(c, n, base, 6, 0.3, 0.12);
  for (int k = 0; k < 4; ++k) c.rect_scale(k * 64, 0, k * 64 + 2, 256, 0.6);   // panel joints
  for (int k = 0; k < 2; ++k) c.rect_scale(0, k * 128, 256, k * 128 + 2, 0.6);
  // Graffiti-like colour blobs.
  for (int k = 0; k < 5; ++k) {
    Rgb col = {rng.uniform(0.1, 0.9), rng.uniform(0.1, 0.9), rng.uniform(0.1, 0.9)};
    int cx = rng.range(0, 255), cy = rng.range(0, 120), r = rng.range(6, 20);
    for (int y = cy - r; y < cy + r; ++y)
      for (int x = cx - 2 * r; x < cx + 2 * r; ++x)
        if (n.value(x / 32.0, y / 32.0, 8) > 0.5 && (x - cx) * (x - cx) / 4 + (y - cy) * (y - cy) < r * r)
          c.at(x, y) = col;
  }
  return c;
}

Canvas foliage(Rng& rng, Rgb base) {
  Noise n(rng.next());
  Canvas c(128, 128, base);
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      double u = (x + 0.5) / c.w, v = (y + 0.5) / c.h;
      double s = 0.5 + 0.5 * n.value(u, v, 32) + 0.4 * n.white(x, y) - 0.3 * n.fbm(u, v, 4, 2);
      c.at(x, y) = scale(base, s);
    }
  return c;
}

Canvas bark(Rng& rng) {
  Noise n(rng.next());
  Canvas c(64, 128, {0.35, 0.27, 0.2});
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      double s = 0.6 + 0.5 * n.value((x + 0.5) / c.w, (y + 0.5) / c.h * 0.1, 16) + 0.2 * n.white(x, y);
      c.at(x, y) = scale({0.35, 0.27, 0.2}, s);
    }
  return c;
}

Canvas car_glass(Rng& rng) {
  Canvas c(64, 64, {0.1, 0.12, 0.15});
  glass(c, rng, 0, 0, 64, 64);
  return c;
}

Canvas metal(Rng& rng, Rgb base) {
  Noise n(rng.next());
  Canvas c(64, 64, base);
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x)
      c.at(x, y) = scale(base, 0.85 + 0.3 * n.value(0.5, (y + 0.5) / c.h, 16) + 0.1 * n.white(x, y));
  return c;
}

}  // namespace

TextureSet make_textures(uint64_t seed, Split split) {
  Rng rng(hash_ints(seed, 0x7e47u));
  const Palette p = palette(split);
  TextureSet s;
  s.images.resize(kMaterialCount);
  s.tile.assign(kMaterialCount, {1.0, 1.0});
  auto put = [&](Material m, const Canvas& c, double u, double v) {
    s.images[m] = c.to_texture();
    s.tile[m] = {u, v};
  };
  put(kAsphalt, asphalt(rng, p), 4, 4);
  put(kPaint, paint(rng), 1, 1);
  Rgb paving = jitter(rng, pick(rng, p.concrete), 0.05);
  put(kSidewalk, tiles(rng, paving, rng.chance(0.5) ? 4 : 8, 0.6, 0.08), 2, 2);
  put(kCurb, tiles(rng, {0.72, 0.71, 0.69}, 2, 0.7, 0.05), 2, 2);
  put(kGrass, grass(rng, p), 4, 4);
  put(kGravel, gravel(rng), 4, 4);
  {
    Noise n(rng.next());
    Canvas roof(128, 128, {0.3, 0.3, 0.3});
    fill_noisy(roof, n, jitter(rng, {0.32, 0.3, 0.3}, 0.1), 8, 0.3, 0.2);
    put(kRoof, roof, 4, 4);
  }
  for (int k = 0; k < kFacadeCount; ++k) {
    double module_w = rng.uniform(2.6, 3.8), floor_h = rng.uniform(2.9, 3.6);
    put(Material(kFacade0 + k), facade(rng, p, k), 4 * module_w, 4 * floor_h);
  }
  put(kWallBrick, bricks(rng, jitter(rng, pick(rng, p.brick), 0.08), {0.62, 0.6, 0.57}, 256, 256, 32, 8),
      2, 2);
  put(kWallConcrete, concrete_wall(rng, p), 4, 4);
  put(kBark, bark(rng), 1, 2);
  put(kFoliage, foliage(rng, jitter(rng, {0.22, 0.38, 0.14}, 0.15)), 2, 2);
  put(kCarPaint, metal(rng, {0.92, 0.92, 0.92}), 2, 2);
  put(kCarGlass, car_glass(rng), 2, 1);
  put(kMetal, metal(rng, {0.55, 0.56, 0.58}), 1, 2);
  put(kTire, metal(rng, {0.1, 0.1, 0.1}), 1, 1);
  put(kHedge, foliage(rng, jitter(rng, {0.16, 0.30, 0.12}, 0.15)), 2, 2);
  return s;
}

}  // namespace ffvo::synth
