// The LOD builder's octree construction, out of core (Potree's scheme, each point stored once):
// a region of more than memory_points points is cut into pieces (octree nodes holding at most
// memory_points, chosen from a histogram over a fine lattice of the region's cube), distributed
// into one partition file, each piece built on its own (recursively, if one fine cell is still
// too full), and the levels between the region's top and its pieces built from the pieces' top
// samples, which then move up. A piece that fits is built in memory: shuffled with a seed of its
// cube (an even, unstreaky sample), each node keeps the first point to reach each cell of its
// grid^3 lattice, the rest go to its children; a node with at most leaf_points points, or at
// max_level, keeps them all.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ffvo/map/lod_octree.h"
#include "lod_temp_file.h"

namespace ffvo::map::lod {

struct BuildNode {
  uint8_t level = 0;
  bool piece_top = false;  // during an upper-level build: stop here, it has its subtree
  std::array<uint32_t, 3> key{};
  std::array<int32_t, 8> child{{-1, -1, -1, -1, -1, -1, -1, -1}};
  uint64_t offset = 0;
  uint32_t count = 0;
  uint64_t checksum = 0;
};

struct TreeParams {
  std::array<double, 3> origin{};
  double size = 0;
  uint32_t grid = 128, leaf_points = 50000, max_level = 24;
  size_t memory_points = 16u << 20;
  std::string temp_dir;  // partition and top files
};

class TreeBuilder {
 public:
  TreeBuilder(const TreeParams& p, PointFile& points_out);
  // Builds the tree of the `n` points in *src (taken: removed as soon as it is partitioned).
  void build(std::unique_ptr<PointFile> src, uint64_t n);

  const std::vector<BuildNode>& nodes() const { return nodes_; }  // [0] the root
  size_t peak_points() const { return peak_points_; }

 private:
  struct Piece;
  void build_region(std::unique_ptr<PointFile>* owned, PointFile& src, uint64_t first, uint64_t n,
                    int32_t node, PointFile* top_sink);
  void build_in_memory(PointFile& src, uint64_t first, uint64_t n, int32_t node, PointFile* top_sink);
  void split(std::vector<LodPoint>& a, std::vector<LodPoint>& b, size_t begin, size_t end, int32_t node,
             bool upper, PointFile* top_sink, int32_t top);
  void emit(int32_t node, const LodPoint* p, size_t n, PointFile* sink);
  uint32_t fixed(float v, int axis) const;
  std::string temp_name(const char* what);
  void hold(size_t points);  // notes points held in memory now
  void release(size_t points);

  TreeParams p_;
  PointFile& out_;
  std::vector<BuildNode> nodes_;
  double scale_ = 0;  // 2^max_level / size
  uint64_t temp_counter_ = 0;
  size_t held_ = 0, peak_points_ = 0;
  std::vector<uint8_t> tags_;
  std::vector<uint64_t> cells_;
};

}  // namespace ffvo::map::lod
