// Known geometry rendered into point maps by exact ray casting: the ground truth for fusion
// tests, and the synthetic stream used to measure fusion memory along a real trajectory.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "ffvo/map/point_map.h"

namespace ffvo::map {

struct Pinhole {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

struct ScenePlane {           // points x with normal.dot(x) == offset
  Eigen::Vector3d normal;     // unit
  double offset = 0;
  std::array<uint8_t, 3> rgb{{128, 128, 128}};
};

struct SceneBox {             // axis-aligned, solid
  Eigen::Vector3d min, max;
  std::array<uint8_t, 3> rgb{{200, 60, 40}};
};

struct Scene {
  std::vector<ScenePlane> planes;
  std::vector<SceneBox> boxes;
  double max_range = 80;      // rays that hit nothing nearer get a low-confidence far point
};

// Casts one ray per pixel centre from the camera (camera-to-world `pose`, OpenCV axes) into
// `scene` given in world coordinates. Hits get logit `hit_logit`; misses get a point at
// max_range along the ray with logit -6 (sigmoid 0.0025, below any sensible threshold).
PointMap render_point_map(const Scene& scene, const Pinhole& cam, const Eigen::Matrix4d& pose,
                          int32_t frame, float hit_logit = 4.0f);

// A driving corridor seen from each pose of a trajectory: a road plane `camera_height` below
// the camera and two facades `half_width` to either side, in the camera's own frame (so the
// corridor follows every turn), coloured by a texture of the world position so that frames
// agree where they overlap. Confidence falls with depth like a network's would.
PointMap corridor_point_map(const Pinhole& cam, const Eigen::Matrix4d& pose, int32_t frame,
                            double camera_height = 1.65, double half_width = 9.0,
                            double facade_height = 12.0, double max_range = 60.0);

}  // namespace ffvo::map
