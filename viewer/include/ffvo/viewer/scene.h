// What the renderer draws, as plain non-owning arrays (no file formats here): a point cloud
// and any number of trajectories with optional camera orientations.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/viewer/vec.h"

namespace ffvo::viewer {

struct PointsView {
  size_t count = 0;
  const float* xyz = nullptr;          // count * 3, world frame
  const uint8_t* rgb = nullptr;        // count * 3, or null
  const float* confidence = nullptr;   // count, in [0, 1], or null
  const int32_t* frame = nullptr;      // count, or null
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

struct Scene {
  PointsView points;
  std::vector<TrajectoryView> trajectories;
  Vec3 up{0, 0, 1};  // world "up" (for height colouring, the ground grid and the views)
};

// Throws ffvo::Error when the scene has nothing to draw, or a point / pose is not finite (the
// message names the index and `what`).
void check_scene(const Scene& s, const std::string& what);

// The world "up" of a driving trajectory: minus the mean of the cameras' y (down) axes. Falls
// back to `fallback` when there are no rotations.
Vec3 up_from_rotations(const TrajectoryView& t, Vec3 fallback);

}  // namespace ffvo::viewer
