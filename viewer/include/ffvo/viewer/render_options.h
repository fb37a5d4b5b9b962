// How a scene is drawn: colour mode, overlays, sizes.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace ffvo::viewer {

enum class ColourMode { kRgb, kHeight, kConfidence, kFrame };
// "rgb" | "height" | "confidence" | "frame"; throws ffvo::Error naming the bad value.
ColourMode parse_colour_mode(const std::string& name);
const char* colour_mode_name(ColourMode m);

struct RenderOptions {
  ColourMode colour = ColourMode::kRgb;
  float point_size = 1.0f;           // pixels
  float line_width = 3.0f;           // trajectories, pixels
  size_t point_budget = 0;           // 0: draw every point; else every k-th (the image says so)
  bool show_points = true;
  bool show_trajectories = true;
  bool show_frustums = true;         // needs rotations
  size_t frustum_every = 0;          // 0: about 40 along each trajectory
  double frustum_size = 0;           // 0: from the view
  bool show_grid = true;
  bool show_scale_bar = true;        // orthographic views
  bool show_legend = true;           // colour mode, trajectory labels, level of detail
  std::array<uint8_t, 3> background{{18, 18, 24}};
};

}  // namespace ffvo::viewer
