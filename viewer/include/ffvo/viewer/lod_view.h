// Drawing a level-of-detail octree (ffvo/map/lod_octree.h) without holding the cloud: which
// nodes a camera needs under a point budget (Potree's rule), and the small sample of the top of
// the tree that stands in for the cloud wherever the viewer needs "the points" as a whole
// (framing, the height colour range, the ground grid, the automatic point size).
// No GL here: the selection is a pure function of the nodes and the camera.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ffvo/map/lod_octree.h"
#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/render_options.h"
#include "ffvo/viewer/scene.h"

namespace ffvo::viewer {

struct LodSelectOptions {
  size_t point_budget = 0;       // 0: no limit
  // A node is refined (its children considered) while its sample lattice's spacing, projected
  // at the node's nearest point, is more than this many pixels: about the point size, so the
  // drawn points close the surface and nothing finer is fetched.
  double min_spacing_px = 1.0;
};

struct LodSelection {
  std::vector<uint32_t> nodes;   // indices into the octree's nodes, every ancestor before its descendants
  size_t points = 0;             // their points, <= the budget unless the root alone exceeds it
  uint32_t deepest = 0;          // deepest level selected
};

// Nodes inside the camera's view volume (their cubes, clipped to the cloud's tight bounds),
// largest projected size first, each refined while its lattice spacing projects above
// opt.min_spacing_px, taken while the running point count stays within the budget (the first
// node that would exceed it ends the selection). A node is only considered once its parent was
// taken, so a node's ancestors are always drawn with it (additive level of detail). The root is
// taken whenever it is in view, even above the budget: a picture needs its coarsest level.
LodSelection select_lod_nodes(const map::LodInfo& info, const std::vector<map::LodNode>& nodes,
                              const Camera& camera, const LodSelectOptions& opt);

// The top levels of the tree, whole levels while they total at most max_points (the root
// always), plus the eight corners of the cloud's tight bounds so that depth ranges fitted to
// the sample (the top-down camera's) cover every point of the tree. Its view() is what a Scene
// with a LOD carries as its points.
struct LodSample {
  std::vector<float> xyz;
  std::vector<uint8_t> rgb;        // empty when the tree has no colours
  std::vector<float> confidence;   // empty when it has no confidence
  size_t nodes = 0;
  PointsView view() const;
};
LodSample lod_sample(const map::LodOctree& lod, size_t max_points = 200000);

// Throws ffvo::Error, naming the folder, for a colour mode the tree cannot show: frame and
// chunk (per-point ids a LOD does not store), confidence when it stores none.
void check_lod_colour_mode(const map::LodOctree& lod, ColourMode mode);

}  // namespace ffvo::viewer
