// Drawing a LOD octree: node selection (budget, screen-space error, culling, ancestors), the
// offscreen picture against the full cloud's, the node cache's bound along a trajectory, and
// the window refining over frames.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "ffvo/map/lod_octree.h"
#include "ffvo/runtime/error.h"
#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/lod_view.h"
#include "ffvo/viewer/offscreen.h"
#include "ffvo/viewer/window.h"
#include "../common/error_message.h"

using namespace ffvo::viewer;
namespace map = ffvo::map;

namespace {

// A 200-unit street along +x: a road (z = 0 +- 2 cm, |y| < 6) and two facades (y = +-9, z up
// to 10), every point its own colour so that a pixel tells which point won it.
struct Street {
  std::vector<float> xyz;
  std::vector<uint8_t> rgb;
  std::vector<double> positions, rotations;  // a camera every 2 units along the road
  Street() {
    uint64_t state = 12345;
    auto uniform = [&] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return double(state >> 11) / double(1ull << 53);
    };
    for (int i = 0; i < 200000; ++i) {
      const double x = 200 * uniform();
      double y, z;
      if (i % 2 == 0) {
        y = 12 * uniform() - 6, z = 0.04 * uniform() - 0.02;
      } else {
        y = (i % 4 == 1 ? 9 : -9) + 0.04 * uniform() - 0.02, z = 10 * uniform();
      }
      xyz.insert(xyz.end(), {float(x), float(y), float(z)});
      rgb.insert(rgb.end(), {uint8_t(40 + (i * 7) % 200), uint8_t(40 + (i * 13) % 200), uint8_t(40 + (i * 29) % 200)});
    }
    for (int k = 0; k <= 100; ++k) {
      positions.insert(positions.end(), {2.0 * k, 0, 1.65});
      // Looking along +x, OpenCV axes: x right = -y, y down = -z, z forward = +x (row-major R).
      rotations.insert(rotations.end(), {0, 0, 1, -1, 0, 0, 0, -1, 0});
    }
  }
  Scene scene() const {
    Scene s;
    s.points = {xyz.size() / 3, xyz.data(), rgb.data(), nullptr, nullptr};
    TrajectoryView t;
    t.count = positions.size() / 3;
    t.positions = positions.data();
    t.rotations = rotations.data();
    s.trajectories.push_back(t);
    s.up = {0, 0, 1};
    return s;
  }
};

// The street as a LOD folder (small nodes, so there are many levels), built once.
struct StreetLod {
  Street street;
  std::string dir;
  std::unique_ptr<map::LodOctree> lod;
  LodSample sample;
  StreetLod() {
    char tmpl[] = "/tmp/ffvo_test_lod_XXXXXX";
    if (!mkdtemp(tmpl)) throw ffvo::Error("mkdtemp failed");
    dir = std::string(tmpl) + "/lod";
    map::LodBuildOptions o;
    o.grid = 32;
    o.leaf_points = 4000;
    map::LodBuilder b(dir, o);
    b.set_attributes(true, false);  // colours, no confidence
    std::vector<map::LodPoint> pts(street.xyz.size() / 3);
    for (size_t i = 0; i < pts.size(); ++i)
      pts[i] = {street.xyz[i * 3], street.xyz[i * 3 + 1], street.xyz[i * 3 + 2], street.rgb[i * 3],
                street.rgb[i * 3 + 1], street.rgb[i * 3 + 2], 0};
    b.add(pts.data(), pts.size());
    b.finish();
    lod.reset(new map::LodOctree(dir));
    sample = lod_sample(*lod, 30000);  // the top levels only (the default would take this whole tree)
  }
  ~StreetLod() {
    lod.reset();
    std::filesystem::remove_all(std::filesystem::path(dir).parent_path());
  }
  Scene scene() const {
    Scene s = street.scene();
    s.points = sample.view();
    s.lod = lod.get();
    return s;
  }
};

const StreetLod& street_lod() {
  static StreetLod s;
  return s;
}

// Parent of every node (the root: itself).
std::vector<uint32_t> parents(const std::vector<map::LodNode>& nodes) {
  std::vector<uint32_t> p(nodes.size(), 0);
  for (uint32_t i = 0; i < nodes.size(); ++i) {
    uint32_t c = nodes[i].first_child;
    for (int k = 0; k < 8; ++k)
      if (nodes[i].child_mask & (1u << k)) p[c++] = i;
  }
  return p;
}

void expect_ancestors_first(const std::vector<map::LodNode>& nodes, const LodSelection& sel) {
  const std::vector<uint32_t> parent = parents(nodes);
  std::set<uint32_t> seen;
  for (uint32_t i : sel.nodes) {
    if (i != 0) {
      EXPECT_TRUE(seen.count(parent[i])) << "node " << i << " drawn without its parent " << parent[i];
    }
    seen.insert(i);
  }
}

Camera top_camera(const Scene& s, int w, int h) {
  TopDownSpec t;
  t.up = {0, 0, 1};
  return top_down_camera(s, t, w, h);
}

RenderOptions bare_options() {
  RenderOptions o;
  o.show_grid = o.show_scale_bar = o.show_legend = o.show_frustums = o.show_trajectories = false;
  o.background = {{0, 0, 0}};
  return o;
}

size_t differing_pixels(const Image& a, const Image& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.rgb.size(); i += 3)
    n += a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] || a.rgb[i + 2] != b.rgb[i + 2];
  return n;
}

// Occupied 8x8-pixel cells (any non-background pixel).
std::vector<bool> coverage(const Image& img) {
  const int cw = (img.width + 7) / 8, ch = (img.height + 7) / 8;
  std::vector<bool> c(size_t(cw) * ch, false);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.pixel(x, y);
      if (p[0] || p[1] || p[2]) c[size_t(y / 8) * cw + x / 8] = true;
    }
  return c;
}

// A copy of the tree with one byte of its last node flipped (a deep node: read only when drawn).
std::string damaged_copy(const StreetLod& s, const std::string& name) {
  const std::string copy = s.dir + "_" + name;
  std::filesystem::remove_all(copy);
  std::filesystem::copy(s.dir, copy);
  const map::LodNode& last = s.lod->nodes().back();
  const std::string points = copy + "/points.bin";
  FILE* f = std::fopen(points.c_str(), "r+b");
  if (!f) throw ffvo::Error("cannot open " + points);
  std::fseek(f, long(last.offset * 16 + 5), SEEK_SET);
  const int c = std::fgetc(f);
  std::fseek(f, long(last.offset * 16 + 5), SEEK_SET);
  std::fputc(c ^ 0x40, f);
  std::fclose(f);
  return copy;
}

// The street drawn from another (e.g. a damaged) octree, framed by that octree's own sample.
Scene street_scene_of(const StreetLod& s, const map::LodOctree& lod, LodSample* sample) {
  *sample = lod_sample(lod, 1000);
  Scene sc = s.street.scene();
  sc.points = sample->view();
  sc.lod = &lod;
  return sc;
}

}  // namespace

TEST(LodSelect, TheTreeHasLevelsToChooseFrom) {
  const StreetLod& s = street_lod();
  EXPECT_EQ(s.lod->info().points, 200000u);
  EXPECT_GE(s.lod->info().levels, 4u);
  EXPECT_GE(s.lod->nodes().size(), 50u);
  // The sample: whole top levels, far fewer points than the cloud, plus the 8 bound corners.
  EXPECT_GT(s.sample.view().count, 1000u);
  EXPECT_LT(s.sample.view().count, 200000u);
}

TEST(LodSelect, TheBudgetIsRespectedAndAncestorsComeFirst) {
  const StreetLod& s = street_lod();
  const Scene sc = s.scene();
  const Camera cam = orbit_camera(sc, orbit_fit(sc), 640, 480);
  size_t previous = 0;
  for (size_t budget : {20000u, 50000u, 100000u, 150000u}) {
    LodSelectOptions o;
    o.point_budget = budget;
    o.min_spacing_px = 0;  // refine everything: only the budget stops the selection
    const LodSelection sel = select_lod_nodes(s.lod->info(), s.lod->nodes(), cam, o);
    size_t sum = 0;
    for (uint32_t i : sel.nodes) sum += s.lod->nodes()[i].count;
    EXPECT_EQ(sum, sel.points);
    EXPECT_LE(sel.points, budget);
    EXPECT_GT(sel.points, budget / 2) << "a budget this far above the root's points is mostly used";
    EXPECT_GT(sel.points, previous);
    previous = sel.points;
    expect_ancestors_first(s.lod->nodes(), sel);
  }
}

TEST(LodSelect, AFarViewPicksFewerAndCoarserNodesThanANearOne) {
  const StreetLod& s = street_lod();
  const Scene sc = s.scene();
  OrbitSpec near_spec;
  near_spec.target = {100, 0, 0};
  near_spec.distance = 60;  // the street is 200 long: nearer, the view runs out of data
  near_spec.pitch_deg = 40;
  OrbitSpec far_spec = near_spec;
  far_spec.distance = 1500;
  LodSelectOptions o;  // no budget: the screen-space error alone decides
  o.min_spacing_px = 1;
  auto select = [&](const Camera& c) { return select_lod_nodes(s.lod->info(), s.lod->nodes(), c, o); };
  const LodSelection near_sel = select(orbit_camera(sc, near_spec, 640, 480));
  const LodSelection far_sel = select(orbit_camera(sc, far_spec, 640, 480));
  EXPECT_LT(far_sel.points, near_sel.points / 2);
  EXPECT_LT(far_sel.nodes.size(), near_sel.nodes.size());
  EXPECT_LT(far_sel.deepest, near_sel.deepest);
  expect_ancestors_first(s.lod->nodes(), near_sel);
  // Orthographic too: zoomed in 20x picks deeper nodes than the fitted top view.
  const Camera fitted = top_camera(sc, 640, 480);
  TopDownSpec zoom;
  zoom.up = {0, 0, 1};
  zoom.fit = false;
  zoom.centre = {100, 0, 0};
  zoom.north = {1, 0, 0};
  zoom.metres_per_pixel = fitted.metres_per_pixel / 20;
  const LodSelection top_far = select(fitted);
  const LodSelection top_near = select(top_down_camera(sc, zoom, 640, 480));
  EXPECT_LT(top_far.deepest, top_near.deepest);
}

TEST(LodSelect, NodesBehindTheChaseCameraAreNotDrawn) {
  const StreetLod& s = street_lod();
  const Scene sc = s.scene();
  ChaseSpec c;
  c.frame = 50;  // x = 100, looking along +x
  const Camera cam = chase_camera(sc, c, 640, 480);
  LodSelectOptions o;
  o.min_spacing_px = 0;  // refine everything in view
  const LodSelection sel = select_lod_nodes(s.lod->info(), s.lod->nodes(), cam, o);
  const Vec3 eye{-cam.view[0] * cam.view[12] - cam.view[1] * cam.view[13] - cam.view[2] * cam.view[14], 0, 0};
  ASSERT_LT(eye.x, 100);
  ASSERT_GT(eye.x, 50);
  const std::set<uint32_t> chosen(sel.nodes.begin(), sel.nodes.end());
  size_t behind = 0;
  for (uint32_t i = 0; i < s.lod->nodes().size(); ++i) {
    std::array<double, 3> lo, hi;
    map::lod_node_bounds(s.lod->info(), s.lod->nodes()[i], lo, hi);
    if (hi[0] < eye.x) {  // the whole cube behind the eye
      ++behind;
      EXPECT_FALSE(chosen.count(i)) << "node " << i << " lies behind the camera";
    }
  }
  EXPECT_GT(behind, 5u);
  EXPECT_GT(sel.nodes.size(), 5u);
  expect_ancestors_first(s.lod->nodes(), sel);
}

TEST(LodSelect, ABudgetAboveTheTotalDrawsEveryNode) {
  const StreetLod& s = street_lod();
  const Scene sc = s.scene();
  LodSelectOptions o;
  o.point_budget = 200001;
  o.min_spacing_px = 0;
  const LodSelection sel = select_lod_nodes(s.lod->info(), s.lod->nodes(), top_camera(sc, 640, 480), o);
  EXPECT_EQ(sel.nodes.size(), s.lod->nodes().size());
  EXPECT_EQ(sel.points, 200000u);
  // One point less than the total: the last node no longer fits.
  o.point_budget = 199999;
  EXPECT_LT(select_lod_nodes(s.lod->info(), s.lod->nodes(), top_camera(sc, 640, 480), o).nodes.size(),
            s.lod->nodes().size());
}

TEST(LodRender, WithTheWholeTreeTheImageIsTheFullCloudsUpToDepthTies) {
  const StreetLod& s = street_lod();
  const Scene full = s.street.scene();
  const Scene lod = s.scene();
  RenderOptions o = bare_options();
  o.point_budget = 200000;
  o.lod_error_px = 1e-9f;  // every node
  for (int view = 0; view < 2; ++view) {
    const Camera cam = view == 0 ? top_camera(full, 480, 320) : orbit_camera(full, orbit_fit(full), 480, 320);
    RenderStats full_stats, lod_stats;
    const Image a = render_offscreen(full, cam, o, &full_stats);
    const Image b = render_offscreen(lod, cam, o, &lod_stats);
    EXPECT_TRUE(lod_stats.lod);
    EXPECT_EQ(lod_stats.points_total, 200000u);
    EXPECT_EQ(lod_stats.points_drawn, 200000u);
    EXPECT_EQ(lod_stats.nodes_drawn, s.lod->nodes().size());
    // The same points cover the same pixels; where two points share a pixel at equal depth
    // (a 24-bit depth buffer with the orbit's near plane at distance / 1000 has steps of about
    // 6e-5 x distance there, ~0.02 units, as deep as the facades' jitter) the one drawn first
    // wins, and the draw order differs: measured 0 pixels from the top,
    // 462 of 153600 (0.30 %) in the orbit.
    size_t lit_a = 0, lit_b = 0;
    for (size_t i = 0; i < a.rgb.size(); i += 3) {
      lit_a += a.rgb[i] || a.rgb[i + 1] || a.rgb[i + 2];
      lit_b += b.rgb[i] || b.rgb[i + 1] || b.rgb[i + 2];
    }
    EXPECT_EQ(lit_a, lit_b) << "view " << view;
    const size_t diff = differing_pixels(a, b);
    EXPECT_LE(diff, view == 0 ? 0u : a.rgb.size() / 3 / 250) << "view " << view;
  }
}

TEST(LodRender, ASmallBudgetDrawsAtMostItAndCoversTheSameArea) {
  const StreetLod& s = street_lod();
  const Scene full = s.street.scene();
  const Scene lod = s.scene();
  const Camera cam = top_camera(full, 480, 320);
  RenderOptions o = bare_options();
  RenderStats fs, ls;
  const Image a = render_offscreen(full, cam, o, &fs);
  o.point_budget = 20000;
  const Image b = render_offscreen(lod, cam, o, &ls);
  EXPECT_LE(ls.points_drawn, 20000u);
  EXPECT_GT(ls.points_drawn, 5000u);
  const std::vector<bool> ca = coverage(a), cb = coverage(b);
  size_t in_a = 0, in_both = 0, only_b = 0;
  for (size_t i = 0; i < ca.size(); ++i) in_a += ca[i], in_both += ca[i] && cb[i], only_b += cb[i] && !ca[i];
  EXPECT_GT(in_a, 100u);
  EXPECT_GE(double(in_both), 0.97 * double(in_a)) << in_both << " of " << in_a << " cells";
  EXPECT_EQ(only_b, 0u);
}

TEST(LodRender, TheCacheStaysUnderItsCapAlongATrajectory) {
  const StreetLod& s = street_lod();
  const Scene lod = s.scene();
  RenderOptions o = bare_options();
  o.point_budget = 15000;
  OffscreenRenderer r(lod, o, 320, 240);
  size_t loaded_before = 0, frames_loading = 0;
  for (size_t f = 0; f < 100; f += 5) {
    ChaseSpec c;
    c.frame = f;
    r.render(chase_camera(lod, c, 320, 240), o, lod.trajectories);
    const RenderStats& st = r.stats();
    EXPECT_LE(st.points_drawn, 15000u);
    EXPECT_LE(st.points_cached, 22500u) << "frame " << f;
    EXPECT_LE(st.peak_points_cached, 22500u) << "frame " << f;
    frames_loading += st.nodes_loaded > loaded_before;
    loaded_before = st.nodes_loaded;
  }
  EXPECT_GT(frames_loading, 10u) << "the camera moves on: new nodes load along the way";
  EXPECT_GT(r.stats().nodes_loaded, s.lod->nodes().size() / 4);
}

TEST(LodRender, EyeDomeLightingShadesLodPointsToo) {
  const StreetLod& s = street_lod();
  const Scene lod = s.scene();
  RenderOptions o = bare_options();
  o.colour = ColourMode::kMono;  // every point 200 grey: only the shading can darken one
  o.point_budget = 50000;
  const Camera cam = orbit_camera(lod, orbit_fit(lod), 320, 240);
  auto shaded = [&](const Image& img, size_t* lit) {
    size_t dark = 0;
    *lit = 0;
    for (size_t i = 0; i < img.rgb.size(); i += 3)
      if (img.rgb[i]) ++*lit, dark += img.rgb[i] < 150;
    return dark;
  };
  size_t lit_plain = 0, lit_edl = 0;
  EXPECT_EQ(shaded(render_offscreen(lod, cam, o), &lit_plain), 0u);
  o.edl = true;
  const size_t dark = shaded(render_offscreen(lod, cam, o), &lit_edl);
  EXPECT_GT(lit_plain, 1000u);
  EXPECT_GT(dark, lit_edl / 50) << "the facades' edges and the far points darken";
}

TEST(LodRender, ColourModesTheTreeCannotShowAreErrors) {
  const StreetLod& s = street_lod();
  const Scene lod = s.scene();
  RenderOptions o = bare_options();
  o.colour = ColourMode::kFrame;
  EXPECT_NE(error_of([&] { render_offscreen(lod, top_camera(lod, 64, 48), o); }).find("needs the full cloud"),
            std::string::npos);
  o.colour = ColourMode::kConfidence;  // built without confidence
  ASSERT_FALSE(s.lod->info().has_confidence);
  EXPECT_NE(error_of([&] { render_offscreen(lod, top_camera(lod, 64, 48), o); }).find("no confidence"),
              std::string::npos);
  o.colour = ColourMode::kHeight;
  EXPECT_EQ(error_of([&] { render_offscreen(lod, top_camera(lod, 64, 48), o); }), "no error");
}

TEST(LodRender, ADamagedNodeIsAnErrorNamingTheFile) {
  const StreetLod& s = street_lod();
  ASSERT_GT(s.lod->nodes().back().level, 2u) << "the damaged node must lie below the sample's levels";
  const std::string copy = damaged_copy(s, "damaged");
  std::string e;
  {
    map::LodOctree damaged(copy);
    LodSample sample;
    const Scene sc = street_scene_of(s, damaged, &sample);
    RenderOptions o = bare_options();
    o.lod_error_px = 1e-9f;
    e = error_of([&] { render_offscreen(sc, top_camera(sc, 64, 48), o); });
  }
  std::filesystem::remove_all(copy);
  EXPECT_NE(e.find("points.bin"), std::string::npos) << e;
}

TEST(Window, LodViewRefinesOverFramesUnderTheLoadBudget) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY (run under xvfb-run)";
  const StreetLod& s = street_lod();
  const Scene lod = s.scene();
  RenderOptions o = bare_options();
  o.point_budget = 100000;
  WindowOptions w;
  w.width = 320;
  w.height = 240;
  w.visible = false;
  w.lod_points_per_frame = 10000;
  WindowViewer v(lod, o, w);
  v.render_frame();
  const RenderStats first = v.render_stats();
  EXPECT_TRUE(first.lod);
  EXPECT_LT(first.nodes_drawn, first.nodes_selected);
  ASSERT_LT(s.lod->nodes()[0].count, 10000u);
  EXPECT_LE(first.points_drawn, 10000u);  // the load budget (the first node would load even above it)
  size_t frames = 1;
  while (v.render_stats().nodes_drawn < v.render_stats().nodes_selected && frames < 100) v.render_frame(), ++frames;
  EXPECT_EQ(v.render_stats().nodes_drawn, v.render_stats().nodes_selected);
  EXPECT_GT(frames, 3u);
  EXPECT_GT(v.render_stats().points_drawn, first.points_drawn);
  const Image img = v.read_back_buffer();
  size_t lit = 0;
  for (size_t i = 0; i < img.rgb.size(); i += 3) lit += img.rgb[i] || img.rgb[i + 1] || img.rgb[i + 2];
  EXPECT_GT(lit, 2000u) << "the street covers about 3300 pixels of this view";
}

TEST(Window, ADamagedLodNodeIsAnErrorFromTheWindowToo) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY (run under xvfb-run)";
  const StreetLod& s = street_lod();
  const std::string copy = damaged_copy(s, "damaged_window");
  std::string e;
  {
    map::LodOctree damaged(copy);
    LodSample sample;
    const Scene sc = street_scene_of(s, damaged, &sample);
    RenderOptions o = bare_options();
    o.lod_error_px = 1e-9f;
    WindowOptions w;
    w.width = 160;
    w.height = 120;
    w.visible = false;
    WindowViewer v(sc, o, w);
    e = error_of([&] {
      for (int k = 0; k < 100; ++k) v.render_frame();  // the load budget reaches the damaged node
    });
  }
  std::filesystem::remove_all(copy);
  EXPECT_NE(e.find("points.bin"), std::string::npos) << e;
}
