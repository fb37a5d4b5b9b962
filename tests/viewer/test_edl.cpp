// Eye-dome lighting on the offscreen backend: a flat street with a raised pavement (a kerb
// step) seen from above, mono points. With EDL the lower side of the step is darkened along
// the edge and flat ground away from it is not; without EDL the edge looks like the rest.
#include <gtest/gtest.h>

#include <vector>

#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/offscreen.h"

using namespace ffvo::viewer;

namespace {

constexpr int kW = 64, kH = 48;

struct Kerb {
  std::vector<float> xyz;
  Kerb() {  // four points a pixel; the pavement (x >= 32) stands 0.5 m above the road
    for (double x = 0.25; x < kW; x += 0.5)
      for (double y = 0.25; y < kH; y += 0.5) xyz.insert(xyz.end(), {float(x), float(y), x >= 32 ? 0.5f : 0.0f});
  }
  Scene scene() const {
    Scene s;
    s.points = {xyz.size() / 3, xyz.data(), nullptr, nullptr, nullptr};
    return s;
  }
};

Camera above(const Scene& s) {
  TopDownSpec t;
  t.up = {0, 0, 1};
  t.north = {0, 1, 0};
  t.fit = false;
  t.centre = {kW / 2.0, kH / 2.0, 0};
  t.metres_per_pixel = 1;
  return top_down_camera(s, t, kW, kH);
}

RenderOptions mono(bool edl) {
  RenderOptions o;
  o.colour = ColourMode::kMono;
  o.show_grid = o.show_scale_bar = o.show_legend = o.show_frustums = false;
  o.background = {{0, 0, 0}};
  o.edl = edl;
  return o;
}

int grey(const Image& img, int x, int y) { return img.pixel(x, y)[0]; }

}  // namespace

TEST(Edl, DarkensTheLowerSideOfAKerbOnly) {
  const Kerb k;
  const Scene s = k.scene();
  const Camera c = above(s);
  const Image plain = render_offscreen(s, c, mono(false));
  const Image shaded = render_offscreen(s, c, mono(true));
  for (int y = 4; y < kH - 4; y += 8) {
    EXPECT_EQ(grey(plain, 31, y), 200) << "row " << y;  // no EDL: the edge is plain grey
    EXPECT_EQ(grey(plain, 10, y), 200);
    EXPECT_LT(grey(shaded, 31, y), 150) << "row " << y;  // EDL: the road next to the kerb darkens
    EXPECT_EQ(grey(shaded, 10, y), 200) << "row " << y;  // flat road: unchanged
    EXPECT_EQ(grey(shaded, 50, y), 200) << "row " << y;  // flat pavement: unchanged
    EXPECT_EQ(grey(shaded, 33, y), 200) << "row " << y;  // the upper side has nothing in front
  }
}

TEST(Edl, StrengthZeroIsNoShadingAndPerspectiveViewsShadeToo) {
  const Kerb k;
  const Scene s = k.scene();
  RenderOptions off = mono(true);
  off.edl_strength = 0;
  const Camera c = above(s);
  EXPECT_EQ(render_offscreen(s, c, off).rgb, render_offscreen(s, c, mono(false)).rgb);
  // An oblique perspective view: somewhere the image gets darker than plain grey.
  OrbitSpec o;
  o.target = {kW / 2.0, kH / 2.0, 0};
  o.distance = 60;
  o.pitch_deg = 50;
  o.yaw_deg = 0;
  const Camera p = orbit_camera(s, o, 160, 120);
  const Image plain = render_offscreen(s, p, mono(false));
  const Image shaded = render_offscreen(s, p, mono(true));
  size_t dark_plain = 0, dark_shaded = 0;
  for (size_t i = 0; i < plain.rgb.size(); i += 3) {
    dark_plain += plain.rgb[i] > 0 && plain.rgb[i] < 150;
    dark_shaded += shaded.rgb[i] > 0 && shaded.rgb[i] < 150;
  }
  EXPECT_EQ(dark_plain, 0u);
  EXPECT_GT(dark_shaded, 20u);
}
