// The window's hooks for inspecting a run (under Xvfb): key 6 and C colour by chunk, and a
// caller's key handler that swaps the scene (ffvo view RUN_DIR: next chunk, worst pair).
#include <gtest/gtest.h>

#include <cstdlib>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "ffvo/viewer/palette.h"
#include "ffvo/viewer/window.h"

using namespace ffvo::viewer;

namespace {

size_t count_colour(const Image& img, std::array<uint8_t, 3> c) {
  size_t n = 0;
  for (size_t i = 0; i < img.rgb.size(); i += 3)
    n += img.rgb[i] == c[0] && img.rgb[i + 1] == c[1] && img.rgb[i + 2] == c[2];
  return n;
}

// A 20x20 grid of points, all of chunk `chunk`, offset by `dx`.
struct Grid {
  std::vector<float> xyz;
  std::vector<uint8_t> rgb;
  std::vector<int32_t> chunk;
  Grid(int c, float dx) {
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j) {
        xyz.insert(xyz.end(), {float(i) + dx, float(j), 0.0f});
        rgb.insert(rgb.end(), {250, 10, 10});
        chunk.push_back(c);
      }
  }
  Scene scene() const {
    Scene s;
    s.points.count = chunk.size();
    s.points.xyz = xyz.data();
    s.points.rgb = rgb.data();
    s.points.chunk = chunk.data();
    return s;
  }
};

}  // namespace

TEST(Window, ColourByChunkKeysAndAKeyHandlerThatSwapsTheScene) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) GTEST_SKIP() << "DISPLAY is not set: the window backend needs an X server (run under xvfb-run -a)";
  const Grid a(1, 0), b(4, 100);
  RenderOptions opt;
  opt.point_size = 4;
  opt.show_legend = false;
  opt.show_grid = false;
  WindowOptions w;
  w.width = 320;
  w.height = 240;
  w.visible = false;
  WindowViewer v(a.scene(), opt, w);
  v.render_frame();
  EXPECT_GT(count_colour(v.read_back_buffer(), {{250, 10, 10}}), 1000u);
  v.key(GLFW_KEY_6);
  EXPECT_EQ(v.options().colour, ColourMode::kChunk);
  v.render_frame();
  EXPECT_GT(count_colour(v.read_back_buffer(), palette_colour(1)), 1000u);
  v.key(GLFW_KEY_C);  // rgb -> chunk -> frame (none) -> confidence (none) -> height
  EXPECT_EQ(v.options().colour, ColourMode::kHeight);

  int calls = 0;
  v.set_key_handler([&](int key, Scene* scene, RenderOptions* o, bool* changed) {
    ++calls;
    if (key != GLFW_KEY_RIGHT_BRACKET) return false;
    *scene = b.scene();  // far off to the side: the view must refit to see it
    o->colour = ColourMode::kChunk;
    *changed = true;
    return true;
  });
  v.key(GLFW_KEY_G);  // not the handler's: the viewer's own toggle still works
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(v.options().show_grid);
  v.key(GLFW_KEY_RIGHT_BRACKET);
  EXPECT_EQ(calls, 2);
  v.render_frame();
  const Image img = v.read_back_buffer();
  EXPECT_GT(count_colour(img, palette_colour(4)), 1000u);
  EXPECT_EQ(count_colour(img, palette_colour(1)), 0u);
}
