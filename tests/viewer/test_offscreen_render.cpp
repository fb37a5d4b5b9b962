// Offscreen (OSMesa llvmpipe) rendering of known geometry through known cameras, checked
// exactly in pixel position and colour.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "ffvo/runtime/error.h"
#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/offscreen.h"
#include "../common/error_message.h"

using namespace ffvo::viewer;

namespace {

constexpr int kW = 64, kH = 48;

RenderOptions bare_options() {
  RenderOptions o;
  o.show_grid = o.show_scale_bar = o.show_legend = o.show_frustums = false;
  o.background = {{0, 0, 0}};
  return o;
}

// Top-down, z up, north +y, one metre per pixel, centred so that world (x, y) lands in pixel
// column floor(x), row floor(kH - y).
Camera pixel_camera(const Scene& s) {
  TopDownSpec t;
  t.up = {0, 0, 1};
  t.north = {0, 1, 0};
  t.fit = false;
  t.centre = {kW / 2.0, kH / 2.0, 0};
  t.metres_per_pixel = 1;
  return top_down_camera(s, t, kW, kH);
}

struct Points {
  std::vector<float> xyz;
  std::vector<uint8_t> rgb;
  void add(double col, double row, double z, uint8_t r, uint8_t g, uint8_t b) {
    xyz.insert(xyz.end(), {float(col + 0.5), float(kH - row - 0.5), float(z)});
    rgb.insert(rgb.end(), {r, g, b});
  }
  PointsView view() const { return {xyz.size() / 3, xyz.data(), rgb.data(), nullptr, nullptr}; }
};

void expect_pixel(const Image& img, int x, int y, uint8_t r, uint8_t g, uint8_t b) {
  const uint8_t* p = img.pixel(x, y);
  EXPECT_EQ(int(p[0]), r) << "pixel " << x << "," << y;
  EXPECT_EQ(int(p[1]), g) << "pixel " << x << "," << y;
  EXPECT_EQ(int(p[2]), b) << "pixel " << x << "," << y;
}

size_t count_non_background(const Image& img) {
  size_t n = 0;
  for (size_t i = 0; i < img.rgb.size(); i += 3) n += img.rgb[i] || img.rgb[i + 1] || img.rgb[i + 2];
  return n;
}

}  // namespace

TEST(OffscreenRender, PointsLandOnExactPixelsWithExactColours) {
  Points pts;
  pts.add(0, 0, 0, 255, 0, 0);        // top-left corner
  pts.add(63, 47, 0, 0, 255, 0);      // bottom-right corner
  pts.add(10, 5, 0, 0, 0, 255);
  pts.add(31, 20, 0.5, 17, 34, 51);
  Scene s;
  s.points = pts.view();
  const Image img = render_offscreen(s, pixel_camera(s), bare_options());
  ASSERT_EQ(img.width, kW);
  ASSERT_EQ(img.height, kH);
  expect_pixel(img, 0, 0, 255, 0, 0);
  expect_pixel(img, 63, 47, 0, 255, 0);
  expect_pixel(img, 10, 5, 0, 0, 255);
  expect_pixel(img, 31, 20, 17, 34, 51);
  EXPECT_EQ(count_non_background(img), 4u);
}

TEST(OffscreenRender, PointSizeCoversASquareAndNearerPointsWin) {
  Points pts;
  pts.add(20, 20, 0.0, 200, 0, 0);
  pts.add(20, 20, 2.0, 0, 200, 0);  // above the red one: the camera looks down, so it wins
  pts.add(40, 30, 2.0, 0, 0, 200);
  pts.add(40, 30, 0.0, 200, 200, 0);
  Scene s;
  s.points = pts.view();
  RenderOptions o = bare_options();
  o.point_size = 3;
  const Image img = render_offscreen(s, pixel_camera(s), o);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      expect_pixel(img, 20 + dx, 20 + dy, 0, 200, 0);
      expect_pixel(img, 40 + dx, 30 + dy, 0, 0, 200);
    }
  EXPECT_EQ(count_non_background(img), 18u);
}

TEST(OffscreenRender, HeightColoursFollowTheRamp) {
  Points pts;
  pts.add(5, 5, 0.0, 1, 1, 1);
  pts.add(6, 5, 10.0, 1, 1, 1);
  Scene s;
  s.points = pts.view();
  RenderOptions o = bare_options();
  o.colour = ColourMode::kHeight;
  const Image img = render_offscreen(s, pixel_camera(s), o);
  expect_pixel(img, 5, 5, 60, 20, 110);   // lowest: the ramp's start
  expect_pixel(img, 6, 5, 220, 45, 35);   // highest: its end
  o.colour = ColourMode::kConfidence;
  EXPECT_NE(error_of([&] { render_offscreen(s, pixel_camera(s), o); }).find("no confidence"),
            std::string::npos);
}

TEST(OffscreenRender, TrajectoryIsALineOfItsColour) {
  std::vector<double> pos = {5.5, kH - 10.5, 1.0, 50.5, kH - 10.5, 1.0};
  Scene s;
  TrajectoryView t;
  t.count = 2;
  t.positions = pos.data();
  t.rgb = {{255, 140, 0}};
  s.trajectories.push_back(t);
  RenderOptions o = bare_options();
  o.line_width = 1;
  const Image img = render_offscreen(s, pixel_camera(s), o);
  for (int x = 6; x < 50; ++x) expect_pixel(img, x, 10, 255, 140, 0);
  for (int x = 0; x < kW; ++x) {
    expect_pixel(img, x, 9, 0, 0, 0);
    expect_pixel(img, x, 11, 0, 0, 0);
  }
}

TEST(OffscreenRender, PerspectiveCameraPutsTheTargetAtTheCentre) {
  Points pts;
  pts.xyz = {0, 0, 0};
  pts.rgb = {10, 250, 130};
  Scene s;
  s.points = pts.view();
  Camera c;
  c.width = 65;
  c.height = 49;
  c.view = look_at({0, -10, 0}, {0, 0, 0}, {0, 0, 1});
  c.proj = perspective(60, 65.0 / 49.0, 0.1, 100);
  const Image img = render_offscreen(s, c, bare_options());
  expect_pixel(img, 32, 24, 10, 250, 130);
  EXPECT_EQ(count_non_background(img), 1u);
}

TEST(OffscreenRender, OutputIsDeterministicAndSurvivesPng) {
  Points pts;
  for (int i = 0; i < 500; ++i)
    pts.add(i % 64, (i * 7) % 48, (i % 5) * 0.3, uint8_t(i), uint8_t(i * 3), uint8_t(i * 5));
  Scene s;
  s.points = pts.view();
  RenderOptions o;  // grid, legend and all
  o.point_size = 2;
  TopDownSpec t;
  const Camera cam = top_down_camera(s, t, 320, 200);
  const Image a = render_offscreen(s, cam, o);
  const Image b = render_offscreen(s, cam, o);
  EXPECT_EQ(a.rgb, b.rgb);
  const std::string path = std::string(FFVO_BINARY_DIR) + "/test_viewer_" + std::to_string(getpid()) + ".png";
  write_png(path, a);
  const Image r = read_png(path);
  std::remove(path.c_str());
  EXPECT_EQ(r.width, a.width);
  EXPECT_EQ(r.height, a.height);
  EXPECT_EQ(r.rgb, a.rgb);
}

TEST(OffscreenRender, PointBudgetDrawsEveryKthPoint) {
  Points pts;
  for (int i = 0; i < 40; ++i) pts.add(i, 10, 0, 255, 255, 255);
  Scene s;
  s.points = pts.view();
  RenderOptions o = bare_options();
  o.point_budget = 10;
  RenderStats st;
  const Image img = render_offscreen(s, pixel_camera(s), o, &st);
  EXPECT_EQ(st.points_total, 40u);
  EXPECT_EQ(st.points_drawn, 10u);
  for (int i = 0; i < 40; ++i) {
    const uint8_t v = i % 4 == 0 ? 255 : 0;
    expect_pixel(img, i, 10, v, v, v);
  }
}

TEST(OffscreenRender, BadInputIsAClearErrorNeverABlackImage) {
  Scene empty;
  EXPECT_NE(error_of([&] { render_offscreen(empty, pixel_camera(empty), bare_options()); })
                .find("nothing to draw"),
            std::string::npos);
  Points pts;
  pts.add(3, 3, 0, 255, 0, 0);
  pts.add(4, 3, 0, 255, 0, 0);
  pts.xyz[4] = std::nanf("");
  Scene bad;
  bad.points = pts.view();
  EXPECT_NE(error_of([&] { render_offscreen(bad, pixel_camera(bad), bare_options()); })
                .find("point 1 is not finite"),
            std::string::npos);
  // A view that contains nothing: the points are far outside the camera.
  Points far;
  far.add(1000, 1000, 0, 255, 0, 0);
  Scene s;
  s.points = far.view();
  EXPECT_NE(error_of([&] { render_offscreen(s, pixel_camera(s), bare_options()); })
                .find("the view contains nothing"),
            std::string::npos);
  // A chase view of a frame the trajectory does not have.
  std::vector<double> pos = {0, 0, 0, 1, 0, 0};
  Scene ts;
  TrajectoryView t;
  t.count = 2;
  t.positions = pos.data();
  ts.trajectories.push_back(t);
  ChaseSpec c;
  c.frame = 5;
  EXPECT_NE(error_of([&] { chase_camera(ts, c, 64, 48); }).find("frame 5"), std::string::npos);
  // Everything hidden: the points are not drawn, so the view holds nothing to draw.
  Points one;
  one.add(3, 3, 0, 255, 0, 0);
  Scene hidden;
  hidden.points = one.view();
  RenderOptions off = bare_options();
  off.show_points = false;
  EXPECT_NE(error_of([&] { render_offscreen(hidden, pixel_camera(hidden), off); }).find("the view contains nothing"),
            std::string::npos);
  // Drawn, but indistinguishable from the background: an error, not a blank picture.
  Points black;
  black.add(3, 3, 0, 0, 0, 0);
  Scene invisible;
  invisible.points = black.view();
  EXPECT_NE(error_of([&] { render_offscreen(invisible, pixel_camera(invisible), bare_options()); })
                .find("all background"),
            std::string::npos);
}
