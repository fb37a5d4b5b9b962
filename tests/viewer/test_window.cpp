// The GLFW window backend, under Xvfb (the suite runs under xvfb-run -a).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "ffvo/viewer/window.h"

using namespace ffvo::viewer;

namespace {

size_t count_colour(const Image& img, uint8_t r, uint8_t g, uint8_t b) {
  size_t n = 0;
  for (size_t i = 0; i < img.rgb.size(); i += 3)
    n += img.rgb[i] == r && img.rgb[i + 1] == g && img.rgb[i + 2] == b;
  return n;
}

}  // namespace

TEST(Window, RendersTogglesAndTakesScreenshots) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) GTEST_SKIP() << "DISPLAY is not set: the window backend needs an X server (run under xvfb-run -a)";
  std::vector<float> xyz;
  std::vector<uint8_t> rgb;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      xyz.insert(xyz.end(), {float(i), float(j), 0.0f});
      rgb.insert(rgb.end(), {250, 10, 10});
    }
  std::vector<double> pos = {0, 0, 1.5, 10, 5, 1.5, 19, 19, 1.5};
  Scene s;
  s.points = {xyz.size() / 3, xyz.data(), rgb.data(), nullptr, nullptr};
  TrajectoryView t;
  t.count = 3;
  t.positions = pos.data();
  t.rgb = kEstimateColour;
  s.trajectories.push_back(t);
  RenderOptions opt;
  opt.point_size = 4;
  opt.show_legend = false;
  WindowOptions w;
  w.width = 320;
  w.height = 240;
  w.screenshot_dir = std::string(FFVO_BINARY_DIR) + "/test_window_shots_" + std::to_string(getpid());
  WindowViewer v(s, opt, w);
  v.render_frame();
  Image img = v.read_back_buffer();
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  EXPECT_GT(count_colour(img, 250, 10, 10), 1000u);  // 400 points of 4x4 pixels, some overlap
  EXPECT_GT(count_colour(img, 255, 140, 0), 20u);     // the trajectory

  v.key(GLFW_KEY_2);  // colour by height: all points at one height get the ramp's start
  EXPECT_EQ(v.options().colour, ColourMode::kHeight);
  v.render_frame();
  img = v.read_back_buffer();
  EXPECT_EQ(count_colour(img, 250, 10, 10), 0u);
  EXPECT_GT(count_colour(img, 60, 20, 110), 1000u);

  v.key(GLFW_KEY_T);  // trajectories off
  v.render_frame();
  img = v.read_back_buffer();
  EXPECT_EQ(count_colour(img, 255, 140, 0), 0u);

  v.key(GLFW_KEY_V);  // chase view behind frame 0
  EXPECT_EQ(v.view_mode(), ViewMode::kChase);
  v.key(GLFW_KEY_RIGHT);
  EXPECT_EQ(v.follow_frame(), 1u);
  v.scroll(2);
  v.drag(30, 10, false);  // leaves the chase view for the orbit
  EXPECT_EQ(v.view_mode(), ViewMode::kOrbit);
  EXPECT_TRUE(v.step());

  const std::string shot = v.screenshot();
  const Image png = read_png(shot);
  EXPECT_EQ(png.width, 320);
  EXPECT_EQ(png.height, 240);
  std::remove(shot.c_str());
  rmdir(w.screenshot_dir.c_str());
}

TEST(Window, EyeDomeLightingDarkensAKerbInTheWindowToo) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) GTEST_SKIP() << "DISPLAY is not set: the window backend needs an X server (run under xvfb-run -a)";
  std::vector<float> xyz;  // a road and a pavement 0.5 higher, four points a unit
  for (double x = 0.25; x < 64; x += 0.5)
    for (double y = 0.25; y < 48; y += 0.5) xyz.insert(xyz.end(), {float(x), float(y), x >= 32 ? 0.5f : 0.0f});
  Scene s;
  s.points = {xyz.size() / 3, xyz.data(), nullptr, nullptr, nullptr};
  RenderOptions opt;
  opt.colour = ColourMode::kMono;
  opt.show_legend = opt.show_grid = opt.show_scale_bar = false;
  opt.point_size = 2;
  WindowOptions w;
  w.width = 128;
  w.height = 96;
  w.visible = false;
  WindowViewer v(s, opt, w);
  auto dark = [&] {
    v.render_frame();
    const Image img = v.read_back_buffer();
    size_t n = 0;
    for (size_t i = 0; i < img.rgb.size(); i += 3) n += img.rgb[i] > 40 && img.rgb[i] < 150;
    return n;
  };
  EXPECT_EQ(dark(), 0u);
  v.key(GLFW_KEY_E);
  EXPECT_TRUE(v.options().edl);
  EXPECT_GT(dark(), 20u);
}
