// Small measures of a chunk that the aligners and the pose graph all need (library-internal).
#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "ffvo/postopt/chunk_store.h"

namespace ffvo::postopt {

// Median of v; 0 when v is empty.
double median_of(std::vector<double> v);

// Median distance of the chunk's points from their cameras over the given frame slots, on a
// sample of ~256 pixels per frame (non-finite and zero points skipped): the chunk's natural
// length. 0 when the chunk has no point maps or no usable pixel.
double median_point_distance(const ChunkData& c, const std::vector<size_t>& slots);

// RMS distance of the camera centres from their centroid (written to *centre when given).
double centre_spread(const std::vector<Eigen::Isometry3d>& poses, Eigen::Vector3d* centre = nullptr);

}  // namespace ffvo::postopt
