// Streaming fusion into a hashed sparse voxel grid. Each occupied voxel keeps running means of
// position, colour and confidence plus a count, so memory grows with the mapped volume (number
// of occupied voxels), not with the number of frames fused. Frames may arrive one at a time or
// a chunk at a time; nothing is kept of a frame after add_frame returns.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "ffvo/map/cloud.h"
#include "ffvo/map/point_filter.h"
#include "ffvo/map/point_map.h"

namespace ffvo::map {

struct FusionStats {
  uint64_t frames = 0;
  uint64_t pixels = 0;        // pixels seen
  uint64_t points_fused = 0;  // pixels that passed the filter
  uint64_t voxels = 0;        // occupied voxels
};

class VoxelMap {
 public:
  // voxel_size > 0 in world units; throws ffvo::Error otherwise. Voxel coordinates are kept in
  // 21 bits a side, so the map spans +-2^20 voxels from the origin (+-105 km at 0.1 m).
  explicit VoxelMap(double voxel_size, FilterOptions filter = {});
  ~VoxelMap();
  VoxelMap(const VoxelMap&) = delete;
  VoxelMap& operator=(const VoxelMap&) = delete;

  // Filters the frame (keep_mask), moves the kept points to the world and fuses them.
  // Throws ffvo::Error (check_point_map) on a malformed frame, and when a point falls outside
  // the representable range.
  void add_frame(const PointMapView& frame);
  void add_chunk(const std::vector<PointMapView>& frames);
  // Fuses one world point (exposed for callers that already filtered their points).
  void add_point(const Eigen::Vector3f& world, const uint8_t rgb[3], float confidence,
                 int32_t frame);

  // The voxel means, one point per voxel seen at least min_count times, in a deterministic
  // (insertion) order.
  Cloud extract(uint32_t min_count = 1) const;

  double voxel_size() const { return voxel_size_; }
  const FusionStats& stats() const { return stats_; }
  size_t memory_bytes() const;  // heap held by the grid (table + voxel blocks)

 private:
  struct Table;
  double voxel_size_;
  FilterOptions filter_;
  FusionStats stats_;
  std::unique_ptr<Table> table_;
};

}  // namespace ffvo::map
