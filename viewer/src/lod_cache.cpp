#include "lod_cache.h"

#include <algorithm>
#include <cstddef>

#include "draw_lists.h"
#include "vertex_layout.h"
#include "ffvo/runtime/error.h"
#include "ffvo/viewer/lod_view.h"

namespace ffvo::viewer {

namespace {

std::array<uint8_t, 3> lod_colour(const map::LodPoint& p, const LodColouring& c, bool has_colour) {
  return colour_of(c.mode, c.range, c.up, {&p.x, has_colour ? &p.r : nullptr, p.confidence / 255.0, 0, 0});
}

}  // namespace

LodCache::LodCache(const gl::Functions& gl, const map::LodOctree& lod)
    : gl_(gl), lod_(lod), entries_(lod.nodes().size()) {}

LodCache::~LodCache() {
  while (!lru_.empty()) evict(lru_.back());
}

void LodCache::set_colouring(const LodColouring& c) {
  check_lod_colour_mode(lod_, c.mode);
  while (!lru_.empty()) evict(lru_.back());
  colouring_ = c;
  colouring_.up = normalized(c.up);
}

void LodCache::upload(uint32_t node) {
  read_buf_.clear();
  lod_.read_node(node, read_buf_);  // throws, naming the file, on a damaged node
  std::vector<Vertex> v;
  v.reserve(read_buf_.size());
  const bool has_colour = lod_.info().has_colour;
  for (const map::LodPoint& p : read_buf_) {
    const auto c = lod_colour(p, colouring_, has_colour);
    v.push_back({p.x, p.y, p.z, c[0], c[1], c[2], 255});
  }
  Entry& e = entries_[node];
  gl_.GenVertexArrays(1, &e.vao);
  gl_.GenBuffers(1, &e.vbo);
  gl_.BindVertexArray(e.vao);
  gl_.BindBuffer(GL_ARRAY_BUFFER, e.vbo);
  gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(Vertex)), v.data(), GL_STATIC_DRAW);
  set_vertex_layout(gl_);
  gl_.BindVertexArray(0);
  if (gl_.GetError() != GL_NO_ERROR)
    throw Error("renderer: OpenGL could not take the points of LOD node " + std::to_string(node) + " (out of memory?)");
  e.count = uint32_t(v.size());
  lru_.push_front(node);
  e.lru = lru_.begin();
  points_ += e.count;
  peak_ = std::max(peak_, points_);
  ++loads_;
}

void LodCache::evict(uint32_t node) {
  Entry& e = entries_[node];
  gl_.DeleteBuffers(1, &e.vbo);
  gl_.DeleteVertexArrays(1, &e.vao);
  points_ -= e.count;
  lru_.erase(e.lru);
  e = Entry{};
}

size_t LodCache::load(const std::vector<uint32_t>& wanted, size_t max_points) {
  ++frame_;
  size_t loaded_points = 0, loaded = 0;
  // Wanted nodes move to the front in reverse order, so the highest priority ends up first.
  for (auto it = wanted.rbegin(); it != wanted.rend(); ++it) {
    Entry& e = entries_[*it];
    e.used = frame_;
    if (e.vbo) lru_.splice(lru_.begin(), lru_, e.lru);
  }
  for (uint32_t node : wanted) {
    if (entries_[node].vbo) continue;
    const size_t n = lod_.nodes()[node].count;
    if (max_points && loaded && loaded_points + n > max_points) break;
    // Make room first, so the cache never holds more than its cap (a selection fits in it).
    while (points_ + n > cap_ && !lru_.empty() && entries_[lru_.back()].used != frame_) evict(lru_.back());
    upload(node);
    loaded_points += n;
    ++loaded;
  }
  while (points_ > cap_ && !lru_.empty() && entries_[lru_.back()].used != frame_) evict(lru_.back());
  return loaded;
}

void LodCache::draw(uint32_t node) const {
  const Entry& e = entries_[node];
  gl_.BindVertexArray(e.vao);
  gl_.DrawArrays(GL_POINTS, 0, GLsizei(e.count));
}

}  // namespace ffvo::viewer
