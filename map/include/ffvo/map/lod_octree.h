// A level-of-detail octree of a point cloud, on disk, read node by node (the scheme of Potree):
// every node keeps a spatially even sample of the points in its cube (at most one point per
// cell of a grid x grid x grid lattice over the cube), the points it did not keep go down to its
// eight children, and a leaf keeps what is left. Each point is stored once, so drawing a node
// and its ancestors gives that node's region at the node's density: a renderer draws the top of
// the tree for a far view and descends where the screen needs more, under a point budget,
// without ever holding the whole cloud.
//
// On disk, a folder:
//   lod.json      what it is (format name and version, point count, bounds, grid, levels) for
//                 people and tools; the reader checks it against the hierarchy;
//   hierarchy.bin the nodes (binary, little-endian, checksummed: the layout is in map/src/lod_format.h);
//   points.bin    every node's points, node after node, 16 bytes a point (LodPoint).
// A folder is written under a temporary name next to the target and renamed when complete.
//
// Standard library + ffvo_runtime only (no Eigen, no Open3D), so the viewer can read it.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ffvo::map {

// One point as stored: world position, colour, confidence quantized to 0..255 (255 * conf,
// rounded; 0 when the source had none).
struct LodPoint {
  float x, y, z;
  uint8_t r, g, b;
  uint8_t confidence;
};
static_assert(sizeof(LodPoint) == 16, "LodPoint is the on-disk record");

struct LodNode {
  uint8_t level = 0;             // 0: the root
  uint8_t child_mask = 0;        // bit k: child k exists (k = 4 * x + 2 * y + z of its octant)
  uint32_t first_child = 0;      // index of the first existing child in LodOctree::nodes; the
                                 // others follow in octant order
  std::array<uint32_t, 3> key{}; // the cube's integer position at its level, each in [0, 2^level)
  uint64_t offset = 0;           // first point, in points, from the start of points.bin
  uint32_t count = 0;            // points stored in this node
  uint64_t checksum = 0;         // of the node's bytes in points.bin (the reader verifies it)
  uint64_t subtree_points = 0;   // points in this node and all its descendants
};

struct LodInfo {
  std::array<double, 3> origin{};   // the root cube's minimum corner
  double size = 0;                  // the root cube's edge
  std::array<float, 3> lo{}, hi{};  // tight bounds of the points
  uint32_t grid = 0;                // sample lattice per node edge
  uint64_t points = 0;
  uint32_t levels = 0;              // deepest level + 1
  bool has_colour = false, has_confidence = false;
};

// Cube of node `n` in world coordinates.
void lod_node_bounds(const LodInfo& info, const LodNode& n, std::array<double, 3>& lo, std::array<double, 3>& hi);
// Spacing of a node's sample lattice: the cube's edge / grid.
double lod_node_spacing(const LodInfo& info, const LodNode& n);

// Opens a LOD folder and reads nodes on demand. Reading is thread-safe (pread on one descriptor).
// Every problem is an ffvo::Error naming the file: not a LOD folder, another format or version,
// a truncated or damaged hierarchy, points.bin shorter than the hierarchy says, a node whose
// bytes fail their checksum.
class LodOctree {
 public:
  explicit LodOctree(const std::string& dir);
  ~LodOctree();
  LodOctree(const LodOctree&) = delete;
  LodOctree& operator=(const LodOctree&) = delete;

  const std::string& dir() const { return dir_; }
  const LodInfo& info() const { return info_; }
  const std::vector<LodNode>& nodes() const { return nodes_; }  // nodes[0] is the root
  // Appends node i's points to `out`.
  void read_node(size_t i, std::vector<LodPoint>& out) const;

 private:
  std::string dir_;
  LodInfo info_;
  std::vector<LodNode> nodes_;
  int fd_ = -1;
};

struct LodBuildOptions {
  uint32_t grid = 128;                     // sample lattice per node edge
  uint32_t leaf_points = 50000;            // a node with more points below it splits
  uint32_t max_level = 24;                 // below this every point stays in the leaf
  size_t memory_points = 4000000;          // points of a piece built in memory (the build holds
                                           // about 2 x 16 bytes x memory_points); >= leaf_points
  std::string temp_dir;                    // spill files; empty: next to the output folder
};

struct LodBuildStats {
  uint64_t points = 0, nodes = 0, bytes = 0;  // bytes: the finished folder on disk
  uint32_t levels = 0;
  double ingest_s = 0, build_s = 0;           // add() calls; finish()
  size_t peak_points_in_memory = 0;           // at once: a piece and its scratch copy, buffers
};

// Builds a LOD folder from points that arrive in batches (a fused map as it grows, a PLY read
// piece by piece): add() appends to a spill file with bounded memory; finish() partitions the
// spill into pieces of at most memory_points, builds each piece's subtree in memory, then the
// levels above the pieces, and writes the folder. The bounds need not be known in advance.
// Destroying an unfinished builder removes its temporary files; the output folder is written
// only by a successful finish(). An existing out_dir is replaced (atomically: the new folder is
// swapped in with one rename) only when it is a LOD folder; anything else there is an error,
// from the constructor and again from finish(). Work files live in "<out_dir>.lodtmp.<pid>.<n>"
// next to it (spills under temp_dir when set); a builder removes those that builders of the
// same out_dir killed mid-build left behind.
class LodBuilder {
 public:
  LodBuilder(const std::string& out_dir, const LodBuildOptions& opt = {});
  ~LodBuilder();
  LodBuilder(const LodBuilder&) = delete;
  LodBuilder& operator=(const LodBuilder&) = delete;

  // What the points carry (lod.json and LodInfo say so; a viewer colours by height when a cloud
  // has no colour). Default: both.
  void set_attributes(bool has_colour, bool has_confidence);
  // Non-finite points are an error naming their index in the stream; the batch is then not
  // added at all.
  void add(const LodPoint* points, size_t n);
  LodBuildStats finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffvo::map
