// The LOD nodes on the GPU: one VBO per node, coloured on the CPU for the current mode when it
// is read (LodOctree::read_node), least recently used nodes evicted beyond a cap in points, so
// memory follows the point budget, not the cloud.
#pragma once
#include <cstddef>
#include <cstdint>
#include <list>
#include <vector>

#include "colour_map.h"
#include "ffvo/map/lod_octree.h"
#include "ffvo/viewer/gl_functions.h"
#include "ffvo/viewer/render_options.h"
#include "ffvo/viewer/vec.h"

namespace ffvo::viewer {

// How node points get their colours (the range comes from the tree's sample).
struct LodColouring {
  ColourMode mode = ColourMode::kRgb;
  ColourRange range;
  Vec3 up{0, 0, 1};
};

class LodCache {
 public:
  // The context of `gl` must be current for the cache's whole life; `lod` must outlive it.
  LodCache(const gl::Functions& gl, const map::LodOctree& lod);
  ~LodCache();
  LodCache(const LodCache&) = delete;
  LodCache& operator=(const LodCache&) = delete;

  // Drops every node (they were coloured for another mode); check_lod_colour_mode's errors.
  void set_colouring(const LodColouring& c);
  void set_cap(size_t points) { cap_ = points; }

  // Starts a frame: `wanted` (a selection, in priority order) is marked used, the missing ones
  // are read and uploaded in that order until `max_points` points were loaded (0: all of them;
  // the first missing node always loads, so a picture refines frame after frame); least
  // recently used nodes are evicted before each load while the cache would hold more than its
  // cap (never a wanted one), so it stays within the cap whenever the selection does.
  // Returns the number of nodes loaded.
  size_t load(const std::vector<uint32_t>& wanted, size_t max_points);
  bool resident(uint32_t node) const { return entries_[node].vbo != 0; }
  // Draws a resident node as GL_POINTS (program and uniforms already set).
  void draw(uint32_t node) const;

  size_t points() const { return points_; }
  size_t nodes() const { return lru_.size(); }
  size_t loads() const { return loads_; }        // nodes read since the cache was made
  size_t peak_points() const { return peak_; }   // most points held at once

 private:
  struct Entry {
    GLuint vao = 0, vbo = 0;
    uint32_t count = 0;
    uint64_t used = 0;                       // frame it was last wanted in
    std::list<uint32_t>::iterator lru;       // its place in lru_, most recent first
  };
  void upload(uint32_t node);
  void evict(uint32_t node);

  const gl::Functions& gl_;
  const map::LodOctree& lod_;
  LodColouring colouring_;
  std::vector<Entry> entries_;               // one per octree node
  std::list<uint32_t> lru_;
  std::vector<map::LodPoint> read_buf_;
  size_t cap_ = ~size_t(0), points_ = 0, loads_ = 0, peak_ = 0;
  uint64_t frame_ = 0;
};

}  // namespace ffvo::viewer
