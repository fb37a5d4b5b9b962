// A global (or per-frame) coloured point cloud with per-point confidence and source frame: the
// output of fusion, the input of the viewer, and what PLY/PCD files carry.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ffvo::map {

struct Cloud {
  std::vector<Eigen::Vector3f> positions;         // world frame, metres (or the model's unit)
  std::vector<std::array<uint8_t, 3>> colors;     // RGB; empty or one per point
  std::vector<float> confidence;                  // sigmoid(conf) in [0, 1]; empty or one per point
  std::vector<int32_t> frame;                     // first frame that saw the point; empty or one per point

  size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  void reserve(size_t n);
  void clear();
};

// Throws ffvo::Error naming `what` when the cloud is empty, an attribute array has the wrong
// length, or a position is not finite (the message gives the point index and its value).
void check_cloud(const Cloud& cloud, const std::string& what);

}  // namespace ffvo::map
