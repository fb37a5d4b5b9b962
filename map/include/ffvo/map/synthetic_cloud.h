// A street-like point cloud synthesized along a trajectory, for scale tests and pictures when
// no network output is at hand: a 12 m road with dashed centre paint 1.65 m below the path,
// facades 9-10 m to either side up to 10 m high (brick tones, windows), and tree crowns in
// between. Points are spread uniformly over arc length; frame = the nearest pose's index.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ffvo/map/cloud.h"

namespace ffvo::map {

// Throws ffvo::Error when there are fewer than two distinct positions or `up` is zero.
Cloud synthesize_street_cloud(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& up,
                              size_t n_points, uint64_t seed = 1);

}  // namespace ffvo::map
