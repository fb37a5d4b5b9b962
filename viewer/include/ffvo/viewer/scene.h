// What the renderer draws, as plain non-owning arrays (no file formats here): a point cloud
// and any number of trajectories with optional camera orientations.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/viewer/vec.h"

namespace ffvo::map {
class LodOctree;  // ffvo/map/lod_octree.h
}

namespace ffvo::viewer {

struct PointsView {
  size_t count = 0;
  const float* xyz = nullptr;          // count * 3, world frame
  const uint8_t* rgb = nullptr;        // count * 3, or null
  const float* confidence = nullptr;   // count, in [0, 1], or null
  const int32_t* frame = nullptr;      // count, or null
  const int32_t* chunk = nullptr;      // count, or null: the chunk each point came from (colour by chunk)
};

struct TrajectoryView {
  size_t count = 0;
  const double* positions = nullptr;   // count * 3, camera centres in the world
  const double* rotations = nullptr;   // count * 9, row-major camera-to-world R (OpenCV axes), or null
  std::array<uint8_t, 3> rgb{{255, 140, 0}};
  std::string label;                   // for the legend, e.g. "ESTIMATE"
};

// Trajectory colours used by the CLI: estimate orange, ground truth cyan.
constexpr std::array<uint8_t, 3> kEstimateColour{{255, 140, 0}};
constexpr std::array<uint8_t, 3> kGroundTruthColour{{40, 200, 255}};

// A world line drawn at the trajectory line width (loop edges, a highlighted frustum).
struct Segment {
  Vec3 a, b;
  std::array<uint8_t, 3> rgb{{255, 255, 255}};
};

// A line of text in the overlay's top-right corner (per-chunk alignment figures).
struct OverlayLine {
  std::string text;
  std::array<uint8_t, 3> rgb{{235, 235, 235}};
};

// An input image shown as a textured quad in the world (its frustum's image plane) and as an
// inset in the bottom-right corner of the picture, framed in `border`.
struct FrameImage {
  int width = 0, height = 0;
  const uint8_t* rgb = nullptr;        // width * height * 3, top row first; null: no image
  std::array<Vec3, 4> corners{};       // world: top-left, top-right, bottom-right, bottom-left
  std::array<uint8_t, 3> border{{255, 225, 0}};
  std::string label;                   // under the inset, e.g. "FRAME 12"
};

struct Scene {
  PointsView points;
  std::vector<TrajectoryView> trajectories;
  Vec3 up{0, 0, 1};  // world "up" (for height colouring, the ground grid and the views)
  std::vector<Segment> segments;
  std::vector<OverlayLine> notes;
  FrameImage image;
  // A level-of-detail octree drawn instead of `points`, node by node under the point budget
  // (lod_view.h); `points` then holds its sample (lod_sample), which frames the views and sets
  // the colour range. Not owned; it must outlive every renderer of the scene.
  const map::LodOctree* lod = nullptr;
};

// Throws ffvo::Error when the scene has nothing to draw, or a point / pose is not finite (the
// message names the index and `what`).
void check_scene(const Scene& s, const std::string& what);

// The world "up" of a driving trajectory: minus the mean of the cameras' y (down) axes. Falls
// back to `fallback` when there are no rotations.
Vec3 up_from_rotations(const TrajectoryView& t, Vec3 fallback);

}  // namespace ffvo::viewer
