// The viewer's parts for inspecting aligned point maps, offscreen and checked in pixels: colour
// by chunk (palette), world segments (loop edges), the frame image as a world quad and an
// inset, and the overlay's text lines.
#include <gtest/gtest.h>

#include <set>

#include "ffvo/runtime/error.h"
#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/offscreen.h"
#include "ffvo/viewer/palette.h"

using namespace ffvo::viewer;

namespace {

constexpr int kW = 96, kH = 64;

RenderOptions bare() {
  RenderOptions o;
  o.show_grid = o.show_scale_bar = o.show_legend = o.show_frustums = false;
  o.background = {{0, 0, 0}};
  return o;
}

// One world unit per pixel, world (x, y) in column floor(x), row floor(h - y).
Camera pixel_camera(const Scene& s, int w = kW, int h = kH) {
  TopDownSpec t;
  t.up = {0, 0, 1};
  t.north = {0, 1, 0};
  t.fit = false;
  t.centre = {w / 2.0, h / 2.0, 0};
  t.metres_per_pixel = 1;
  return top_down_camera(s, t, w, h);
}

size_t count_colour(const Image& img, std::array<uint8_t, 3> c) {
  size_t n = 0;
  for (size_t i = 0; i < img.rgb.size(); i += 3)
    n += img.rgb[i] == c[0] && img.rgb[i + 1] == c[1] && img.rgb[i + 2] == c[2];
  return n;
}

// Two overlapping 20x20 patches of points from chunks 2 and 3, the second 1 unit higher.
struct Patches {
  std::vector<float> xyz;
  std::vector<int32_t> chunk;
  std::vector<uint8_t> rgb;
  Patches() {
    for (int c = 0; c < 2; ++c)
      for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 20; ++x) {
          xyz.insert(xyz.end(), {float(10 + 15 * c + x + 0.5), float(20 + y + 0.5), float(c)});
          chunk.push_back(2 + c);
          rgb.insert(rgb.end(), {90, 90, 90});
        }
  }
  PointsView view() const {
    PointsView v;
    v.count = chunk.size();
    v.xyz = xyz.data();
    v.rgb = rgb.data();
    v.chunk = chunk.data();
    return v;
  }
};

}  // namespace

TEST(InspectOverlays, PaletteColoursAreDistinctAndRepeatAfterTheirSize) {
  std::set<std::array<uint8_t, 3>> seen;
  for (size_t k = 0; k < kPaletteSize; ++k) seen.insert(palette_colour(k));
  EXPECT_EQ(seen.size(), kPaletteSize);
  EXPECT_EQ(palette_colour(3), palette_colour(3 + kPaletteSize));
  EXPECT_EQ(seen.count({{0, 0, 0}}), 0u);
  EXPECT_EQ(seen.count(kEstimateColour), 0u);
}

TEST(InspectOverlays, ColourByChunkPaintsEachChunkItsPaletteColour) {
  Patches p;
  Scene s;
  s.points = p.view();
  RenderOptions o = bare();
  o.colour = parse_colour_mode("chunk");
  EXPECT_EQ(o.colour, ColourMode::kChunk);
  const Image img = render_offscreen(s, pixel_camera(s), o);
  // Chunk 3 lies above chunk 2 where they overlap (5 columns), so it covers 400 pixels, chunk 2 300.
  EXPECT_EQ(count_colour(img, palette_colour(3)), 400u);
  EXPECT_EQ(count_colour(img, palette_colour(2)), 300u);
  const uint8_t* px = img.pixel(12, kH - 25);
  EXPECT_EQ(px[0], palette_colour(2)[0]);
  // Points without chunk indices cannot be coloured by chunk: an error, not a guess.
  s.points.chunk = nullptr;
  EXPECT_THROW(render_offscreen(s, pixel_camera(s), o), ffvo::Error);
}

TEST(InspectOverlays, SegmentsAreDrawnInTheirColourAlongTheirLine) {
  Patches p;
  Scene s;
  s.points = p.view();
  s.segments.push_back({{5.5, 5.5, 0}, {85.5, 5.5, 0}, {{255, 60, 200}}});
  RenderOptions o = bare();
  o.line_width = 1;
  const Image img = render_offscreen(s, pixel_camera(s), o);
  size_t on_line = 0;
  for (int x = 6; x < 85; ++x) {
    const uint8_t* q = img.pixel(x, kH - 6);
    on_line += q[0] == 255 && q[1] == 60 && q[2] == 200;
  }
  EXPECT_GE(on_line, 75u);
  EXPECT_LE(count_colour(img, {{255, 60, 200}}), 90u);  // a thin line, not a smear
}

TEST(InspectOverlays, FrameImageIsATexturedQuadAndAnInsetWithItsBorder) {
  // A 4x2 image of distinct colours on a quad spanning world x 60..76, y 40..48 (4 px cells).
  std::vector<uint8_t> im;
  for (int i = 0; i < 8; ++i) im.insert(im.end(), {uint8_t(30 * i + 10), uint8_t(200 - 20 * i), 77});
  Scene s;
  std::vector<float> one{1.5f, 1.5f, 0.f};
  s.points.count = 1;
  s.points.xyz = one.data();
  s.image.width = 4;
  s.image.height = 2;
  s.image.rgb = im.data();
  s.image.corners = {Vec3{60, 48, 0}, Vec3{76, 48, 0}, Vec3{76, 40, 0}, Vec3{60, 40, 0}};
  RenderOptions o = bare();
  const Image img = render_offscreen(s, pixel_camera(s), o);
  // World quad: pixel (x, y) of the image covers columns 60 + 4x .. +3, rows kH - 48 + 4y .. +3.
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      const uint8_t* q = img.pixel(60 + 4 * x + 2, kH - 48 + 4 * y + 2);
      const uint8_t* want = im.data() + (y * 4 + x) * 3;
      EXPECT_EQ(int(q[0]), want[0]) << x << "," << y;
      EXPECT_EQ(int(q[1]), want[1]) << x << "," << y;
    }
  EXPECT_EQ(count_colour(img, s.image.border), 0u);  // no inset without the legend
  // With the legend on: an inset in the bottom-right corner, framed in the border colour.
  o.show_legend = true;
  const Image with_inset = render_offscreen(s, pixel_camera(s, 400, 300), o);
  EXPECT_GT(count_colour(with_inset, s.image.border), 20u);
  const uint8_t* corner = with_inset.pixel(400 - 16 - 2, 300 - 16 - 2);  // the last image pixel
  EXPECT_EQ(int(corner[0]), im[7 * 3]);
  EXPECT_EQ(int(corner[1]), im[7 * 3 + 1]);
}

TEST(InspectOverlays, NotesAreWrittenTopRightInTheirColour) {
  Patches p;
  Scene s;
  s.points = p.view();
  RenderOptions o = bare();
  o.show_legend = true;
  const Camera cam = pixel_camera(s, 400, 300);
  const Image without = render_offscreen(s, cam, o);
  s.notes.push_back({"CHUNK 3 SCALE 1.01", {{10, 250, 20}}});
  const Image with = render_offscreen(s, cam, o);
  EXPECT_EQ(count_colour(without, {{10, 250, 20}}), 0u);
  const size_t lit = count_colour(with, {{10, 250, 20}});
  EXPECT_GT(lit, 100u);
  // All of it in the top band, right of the middle (18 characters of 12 px end 16 px from the edge).
  size_t top_right = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 400 - 16 - 18 * 12; x < 400; ++x) {
      const uint8_t* q = with.pixel(x, y);
      top_right += q[0] == 10 && q[1] == 250 && q[2] == 20;
    }
  EXPECT_EQ(top_right, lit);
}
