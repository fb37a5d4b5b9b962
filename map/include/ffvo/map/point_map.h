// One frame of network output as fusion consumes it: per-pixel local points in the camera frame
// (OpenCV convention, z = depth > 0), confidence logits, the image colours, and the frame's
// camera-to-world pose (spec/pi3.md sections 5-6).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace ffvo::map {

// A non-owning view; arrays are row-major H x W (x 3 for points and colours).
struct PointMapView {
  int width = 0, height = 0;
  int32_t frame = 0;
  const float* local_points = nullptr;   // H*W*3
  const float* conf_logits = nullptr;    // H*W, raw logits (sigmoid is applied by the filter)
  const uint8_t* rgb = nullptr;          // H*W*3, may be null (points then come out grey)
  Eigen::Matrix4d cam_to_world = Eigen::Matrix4d::Identity();
};

// An owning frame, e.g. from a synthetic source or a decoded chunk.
struct PointMap {
  int width = 0, height = 0;
  int32_t frame = 0;
  std::vector<float> local_points, conf_logits;
  std::vector<uint8_t> rgb;
  Eigen::Matrix4d cam_to_world = Eigen::Matrix4d::Identity();

  void resize(int w, int h);
  PointMapView view() const;
};

// Throws ffvo::Error naming `what` for a non-positive size, a missing array or a pose that is
// not finite or not rigid (|det R - 1| > 1e-3, with any scale removed first: Sim(3) chunk
// poses are accepted).
void check_point_map(const PointMapView& m, const std::string& what);

}  // namespace ffvo::map
