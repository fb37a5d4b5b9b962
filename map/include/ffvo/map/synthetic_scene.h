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

// A static street along a trajectory, the same for every frame (as a real scene is): facades
// `half_width` to either side of the path, split into `segment`-long wall panels (panels that
// would stand within 8 m of any part of the path, e.g. across a crossing the drive passes
// again, are left out), and a level road `camera_height` below each camera. Frames are ray
// cast from any pose; confidence falls with depth as a network's does (logit 4 - depth / 8).
class StreetWorld {
 public:
  // Throws ffvo::Error when the path has fewer than two distinct positions or up is zero.
  StreetWorld(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& up,
              double half_width = 9.0, double facade_height = 12.0, double segment = 10.0);
  PointMap render(const Pinhole& cam, const Eigen::Matrix4d& pose, int32_t frame,
                  double camera_height = 1.65, double max_range = 40.0) const;
  size_t panel_count() const { return panels_.size(); }

 private:
  struct Panel {
    Eigen::Vector3d p0, p1, normal;  // bottom edge, unit normal
  };
  std::vector<Panel> panels_;
  std::vector<std::vector<uint32_t>> cells_;  // panel indices by ground cell
  Eigen::Vector3d up_, e1_, e2_;
  double facade_height_, cell_;
  int64_t nx_ = 0, ny_ = 0;
  double ox_ = 0, oy_ = 0;
};

}  // namespace ffvo::map
