// How a scene is drawn: colour mode, overlays, sizes.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace ffvo::viewer {

enum class ColourMode { kRgb, kHeight, kConfidence, kFrame, kMono, kChunk };
// "rgb" | "height" | "confidence" | "frame" | "mono" (one grey) | "chunk" (palette_colour of
// the point's chunk); throws ffvo::Error naming the bad value.
ColourMode parse_colour_mode(const std::string& name);
const char* colour_mode_name(ColourMode m);

struct RenderOptions {
  ColourMode colour = ColourMode::kRgb;
  float point_size = 1.0f;           // pixels
  float line_width = 3.0f;           // trajectories, pixels
  size_t point_budget = 0;           // 0: draw every point; else every k-th (a LOD: the nodes' points)
  bool show_points = true;
  bool show_trajectories = true;
  bool show_frustums = true;         // needs rotations
  size_t frustum_every = 0;          // 0: about 40 along each trajectory
  double frustum_size = 0;           // 0: from the view
  bool show_grid = true;
  bool show_scale_bar = true;        // orthographic views
  bool show_legend = true;           // colour mode, trajectory labels, level of detail
  // Eye-dome lighting (Potree, CloudCompare): a screen-space pass over the points' depth that
  // darkens each pixel by how much its neighbours stand in front of it, so kerbs and facades
  // show without colour. shade = exp(-edl_strength * 300 * mean over 8 neighbours at
  // edl_radius pixels of max(0, log2 depth - log2 neighbour depth)).
  bool edl = false;
  float edl_strength = 1.0f;
  float edl_radius = 1.5f;           // pixels
  // Level of detail (Scene::lod): refine a node while its lattice spacing projects to more than
  // this many pixels (0: the point size), and read at most lod_load_points points of missing
  // nodes per draw (0: all the view needs; the window loads a little each frame and refines).
  float lod_error_px = 0;
  size_t lod_load_points = 0;
  bool metric = false;               // world units are metres: the scale bar and legend say "m"
  std::array<uint8_t, 3> background{{18, 18, 24}};
};

}  // namespace ffvo::viewer
