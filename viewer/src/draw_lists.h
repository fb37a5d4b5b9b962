// Everything but the points, as vertex lists the renderer uploads each frame: the ground grid,
// trajectories and frustums in world coordinates, and the legend / scale bar in pixels.
// No GL here, so the geometry can be reasoned about (and tested) on its own.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "colour_map.h"
#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/render_options.h"
#include "ffvo/viewer/renderer.h"
#include "ffvo/viewer/scene.h"

namespace ffvo::viewer {

struct Vertex {
  float x, y, z;
  uint8_t r, g, b, a;
};

struct DrawLists {
  std::vector<Vertex> grid;        // GL_LINES, 1 px
  std::vector<Vertex> trajectory;  // GL_LINES, opt.line_width
  std::vector<Vertex> frustums;    // GL_LINES, 1 px
  // Pixel coordinates, origin bottom-left.
  std::vector<Vertex> ui_triangles;
  std::vector<Vertex> ui_lines;
  std::vector<Vertex> ui_text;     // GL_POINTS, one per lit font cell
  float text_cell = 2;             // point size of a font cell
};

// A "nice" number (1, 2 or 5 times a power of ten) not above x.
double nice_floor(double x);

void build_world_lists(const Scene& s, const Camera& c, const RenderOptions& opt,
                       double ground_height, DrawLists* out);
void build_overlay(const Scene& s, const Camera& c, const RenderOptions& opt,
                   const RenderStats& stats, const ColourRange& range, DrawLists* out);

}  // namespace ffvo::viewer
