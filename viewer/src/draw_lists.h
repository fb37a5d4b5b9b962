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
  std::vector<Vertex> segments;    // GL_LINES, opt.line_width (Scene::segments)
  std::vector<Vertex> image;       // GL_TRIANGLES, depth tested (Scene::image in the world)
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
// Scene::image: a grid of one-colour cells (at most max_cells columns) spanning the image's
// world corners, and an inset of it `inset_width` pixels wide, bottom-right, `margin` from the
// edges, framed in its border colour; returns the inset's top (pixels from the image top).
void append_image_quad(const FrameImage& im, size_t max_cells, std::vector<Vertex>* out);
double append_image_inset(const FrameImage& im, const Camera& c, double inset_width, double margin,
                          std::vector<Vertex>* triangles);

void build_overlay(const Scene& s, const Camera& c, const RenderOptions& opt,
                   const RenderStats& stats, const ColourRange& range, DrawLists* out);

}  // namespace ffvo::viewer
