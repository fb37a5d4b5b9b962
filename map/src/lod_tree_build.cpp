#include "lod_tree_build.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "ffvo/runtime/error.h"
#include "lod_format.h"

namespace ffvo::map::lod {

namespace {

// Histogram lattice of a region: 2^7 cells an edge (2 Mi cells, 16 MiB of counts), deep enough
// that a kilometre-scale map splits into pieces of a few million points in one pass.
constexpr uint32_t kHistogramDepth = 7;
constexpr size_t kChunkPoints = size_t(1) << 20;  // points read at once in the streaming passes

uint64_t splitmix64(uint64_t& s) {
  uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Fisher-Yates with our own generator and range reduction, so a build is byte-identical on
// every standard library (std::shuffle's output is implementation-defined).
void shuffle(std::vector<LodPoint>& v, uint64_t seed) {
  uint64_t s = seed;
  for (size_t i = v.size(); i > 1; --i) {
    const size_t j = size_t((unsigned __int128)splitmix64(s) * i >> 64);
    std::swap(v[i - 1], v[j]);
  }
}

uint64_t cube_seed(const BuildNode& n) {
  uint64_t s = 0x6C6F645F73656564ull ^ n.level;
  for (uint32_t k : n.key) {
    s ^= k;
    splitmix64(s);
  }
  return splitmix64(s);
}

}  // namespace

struct TreeBuilder::Piece {
  int32_t node;
  uint64_t count, first;
};

TreeBuilder::TreeBuilder(const TreeParams& p, PointFile& points_out) : p_(p), out_(points_out) {
  scale_ = double(uint64_t(1) << p_.max_level) / p_.size;
}

void TreeBuilder::hold(size_t points) {
  held_ += points;
  peak_points_ = std::max(peak_points_, held_);
}
void TreeBuilder::release(size_t points) { held_ -= std::min(held_, points); }

std::string TreeBuilder::temp_name(const char* what) {
  return p_.temp_dir + "/" + what + "." + std::to_string(temp_counter_++) + ".bin";
}

uint32_t TreeBuilder::fixed(float v, int axis) const {
  const double t = (double(v) - p_.origin[axis]) * scale_;
  const double top = double((uint64_t(1) << p_.max_level) - 1);
  if (!(t > 0)) return 0;
  return t >= top ? uint32_t(top) : uint32_t(t);
}

void TreeBuilder::build(std::unique_ptr<PointFile> src, uint64_t n) {
  nodes_.assign(1, BuildNode{});
  PointFile& s = *src;
  build_region(&src, s, 0, n, 0, nullptr);
}

void TreeBuilder::emit(int32_t node, const LodPoint* p, size_t n, PointFile* sink) {
  if (sink) {  // a region's top sample: it goes up to the levels above, placed there later
    sink->append(p, n);
    return;
  }
  if (n > UINT32_MAX)
    throw Error("LOD build: more than 2^32 points in one node at the deepest level (repeated points?)");
  BuildNode& nd = nodes_[size_t(node)];
  nd.offset = out_.size();
  nd.count = uint32_t(n);
  nd.checksum = checksum(p, n * sizeof(LodPoint));
  out_.append(p, n);
}

void TreeBuilder::split(std::vector<LodPoint>& a, std::vector<LodPoint>& b, size_t begin, size_t end,
                        int32_t node, bool upper, PointFile* top_sink, int32_t top) {
  PointFile* sink = node == top ? top_sink : nullptr;
  const size_t n = end - begin;
  const BuildNode nd = nodes_[size_t(node)];
  const bool leaf = upper ? (node != top && nd.piece_top)
                          : (n <= p_.leaf_points || nd.level >= p_.max_level);
  if (leaf) {
    emit(node, a.data() + begin, n, sink);
    return;
  }
  // The sample: the first point (in the shuffled order) to reach each lattice cell. Cells are
  // computed from lod_node_bounds / lod_node_spacing's arithmetic so that a reader recomputing
  // them gets the same cells.
  const double edge = p_.size / double(uint64_t(1) << nd.level);
  const double spacing = edge / double(p_.grid);
  double lo[3];
  for (int ax = 0; ax < 3; ++ax) lo[ax] = p_.origin[ax] + edge * double(nd.key[ax]);
  const uint64_t g = p_.grid;
  const uint64_t lattice = g * g * g;
  // Occupied cells: a bitmap of the lattice when the node has many points (128^3 bits is
  // 256 KiB, cache-resident, where a hash table of millions of points is not), else a hash set.
  // Both are exact, so the output does not depend on which was used.
  const bool bitmap = lattice <= (uint64_t(1) << 27) && uint64_t(n) * 64 >= lattice;
  size_t cap = 16;
  if (bitmap) {
    cells_.assign(size_t((lattice + 63) / 64), 0);
  } else {
    while (cap < 2 * std::min<uint64_t>(n, lattice)) cap <<= 1;
    cells_.assign(cap, ~uint64_t(0));
  }
  tags_.resize(n);
  const uint32_t shift = p_.max_level - nd.level - 1;  // the octant's bit in fixed()
  size_t counts[9] = {};
  for (size_t i = 0; i < n; ++i) {
    const LodPoint& pt = a[begin + i];
    const float v[3] = {pt.x, pt.y, pt.z};
    uint64_t cell = 0;
    for (int ax = 0; ax < 3; ++ax) {
      double c = (double(v[ax]) - lo[ax]) / spacing;
      uint64_t ci = c > 0 ? uint64_t(c) : 0;
      cell = cell * g + std::min<uint64_t>(ci, g - 1);
    }
    bool fresh = false;
    if (bitmap) {
      uint64_t& w = cells_[size_t(cell >> 6)];
      const uint64_t m = uint64_t(1) << (cell & 63);
      fresh = !(w & m);
      w |= m;
    } else {
      size_t h = size_t((cell * 0x9E3779B97F4A7C15ull) >> 20) & (cap - 1);
      while (true) {
        if (cells_[h] == cell) break;
        if (cells_[h] == ~uint64_t(0)) {
          cells_[h] = cell;
          fresh = true;
          break;
        }
        h = (h + 1) & (cap - 1);
      }
    }
    uint8_t tag = 0;  // 0: kept here, 1 + octant: goes down
    if (!fresh)
      tag = uint8_t(1 + (((fixed(pt.x, 0) >> shift) & 1) << 2 | ((fixed(pt.y, 1) >> shift) & 1) << 1 |
                         ((fixed(pt.z, 2) >> shift) & 1)));
    tags_[i] = tag;
    ++counts[tag];
  }
  size_t at[9];
  at[0] = begin;
  for (int t = 1; t < 9; ++t) at[t] = at[t - 1] + counts[t - 1];
  const size_t start[9] = {at[0], at[1], at[2], at[3], at[4], at[5], at[6], at[7], at[8]};
  for (size_t i = 0; i < n; ++i) b[at[tags_[i]]++] = a[begin + i];
  emit(node, b.data() + begin, counts[0], sink);
  for (int oct = 0; oct < 8; ++oct) {
    if (counts[oct + 1] == 0) continue;
    int32_t child = nodes_[size_t(node)].child[oct];
    if (child < 0) {
      if (upper) throw std::logic_error("LOD build: a piece's sample point outside every piece");
      BuildNode c;
      c.level = uint8_t(nd.level + 1);
      c.key = {2 * nd.key[0] + ((oct >> 2) & 1), 2 * nd.key[1] + ((oct >> 1) & 1), 2 * nd.key[2] + (oct & 1)};
      c.checksum = checksum(nullptr, 0);
      child = int32_t(nodes_.size());
      nodes_.push_back(c);
      nodes_[size_t(node)].child[oct] = child;
    }
    split(b, a, start[oct + 1], start[oct + 1] + counts[oct + 1], child, upper, top_sink, top);
  }
}

void TreeBuilder::build_in_memory(PointFile& src, uint64_t first, uint64_t n, int32_t node,
                                  PointFile* top_sink) {
  std::vector<LodPoint> a(n), b(n);
  hold(2 * n);
  src.read(first, n, a.data());
  shuffle(a, cube_seed(nodes_[size_t(node)]));
  split(a, b, 0, n, node, false, top_sink, node);
  release(2 * n);
}

void TreeBuilder::build_region(std::unique_ptr<PointFile>* owned, PointFile& src, uint64_t first,
                               uint64_t n, int32_t node, PointFile* top_sink) {
  const BuildNode top = nodes_[size_t(node)];
  if (n <= p_.memory_points || top.level >= p_.max_level) {
    build_in_memory(src, first, n, node, top_sink);
    if (owned) owned->reset();
    return;
  }
  const uint32_t k = std::min<uint32_t>(kHistogramDepth, p_.max_level - top.level);
  const uint32_t shift = p_.max_level - top.level - k;
  const uint32_t mask = (1u << k) - 1;
  auto fine_cell = [&](const LodPoint& pt) {
    const uint32_t c[3] = {(fixed(pt.x, 0) >> shift) & mask, (fixed(pt.y, 1) >> shift) & mask,
                           (fixed(pt.z, 2) >> shift) & mask};
    uint32_t m = 0;
    for (int t = int(k) - 1; t >= 0; --t)
      m = m << 3 | ((c[0] >> t) & 1) << 2 | ((c[1] >> t) & 1) << 1 | ((c[2] >> t) & 1);
    return m;
  };
  std::vector<LodPoint> chunk(std::min<uint64_t>(n, kChunkPoints));
  hold(chunk.size());

  // (a) Histogram (Morton order: a cell's parent is its index / 8), summed up to the region top.
  std::vector<std::vector<uint64_t>> pyr(k + 1);
  pyr[k].assign(size_t(1) << (3 * k), 0);
  for (uint64_t at = 0; at < n; at += chunk.size()) {
    const size_t m = size_t(std::min<uint64_t>(chunk.size(), n - at));
    src.read(first + at, m, chunk.data());
    for (size_t i = 0; i < m; ++i) ++pyr[k][fine_cell(chunk[i])];
  }
  for (int j = int(k) - 1; j >= 0; --j) {
    pyr[j].assign(size_t(1) << (3 * j), 0);
    for (size_t c = 0; c < pyr[j + 1].size(); ++c) pyr[j][c >> 3] += pyr[j + 1][c];
  }
  // Pieces: the shallowest nodes holding at most memory_points (or the finest cells).
  std::vector<Piece> pieces;
  std::vector<uint32_t> fine_piece(pyr[k].size(), 0);
  auto descend = [&](auto&& self, uint32_t j, uint32_t m, int32_t id) -> void {
    const uint64_t count = pyr[j][m];
    if (count <= p_.memory_points || j == k) {
      nodes_[size_t(id)].piece_top = true;
      const uint32_t span = 3 * (k - j);
      std::fill(fine_piece.begin() + (size_t(m) << span), fine_piece.begin() + (size_t(m + 1) << span),
                uint32_t(pieces.size()));
      pieces.push_back({id, count, 0});
      return;
    }
    for (uint32_t oct = 0; oct < 8; ++oct) {
      if (pyr[j + 1][8 * m + oct] == 0) continue;
      const BuildNode parent = nodes_[size_t(id)];
      BuildNode c;
      c.level = uint8_t(parent.level + 1);
      c.key = {2 * parent.key[0] + ((oct >> 2) & 1), 2 * parent.key[1] + ((oct >> 1) & 1),
               2 * parent.key[2] + (oct & 1)};
      c.checksum = checksum(nullptr, 0);
      const int32_t cid = int32_t(nodes_.size());
      nodes_.push_back(c);
      nodes_[size_t(id)].child[oct] = cid;
      self(self, j + 1, 8 * m + oct, cid);
    }
  };
  descend(descend, 0, 0, node);
  pyr.clear();
  pyr.shrink_to_fit();
  uint64_t off = 0;
  for (Piece& pc : pieces) {
    pc.first = off;
    off += pc.count;
  }

  // (b) One pass distributing the region into one partition file, piece after piece.
  auto part = std::make_unique<PointFile>(temp_name("part"), 1);
  {
    const size_t budget = std::min<size_t>(p_.memory_points, size_t(1) << 21);
    const size_t cap = std::clamp<size_t>(budget / pieces.size(), 64, 65536);
    std::vector<LodPoint> bufs(pieces.size() * cap);
    hold(bufs.size());
    std::vector<size_t> fill(pieces.size(), 0);
    std::vector<uint64_t> cursor(pieces.size());
    for (size_t i = 0; i < pieces.size(); ++i) cursor[i] = pieces[i].first;
    auto drain = [&](size_t pi) {
      part->write_at(cursor[pi], bufs.data() + pi * cap, fill[pi]);
      cursor[pi] += fill[pi];
      fill[pi] = 0;
    };
    for (uint64_t at = 0; at < n; at += chunk.size()) {
      const size_t m = size_t(std::min<uint64_t>(chunk.size(), n - at));
      src.read(first + at, m, chunk.data());
      for (size_t i = 0; i < m; ++i) {
        const uint32_t pi = fine_piece[fine_cell(chunk[i])];
        bufs[pi * cap + fill[pi]++] = chunk[i];
        if (fill[pi] == cap) drain(pi);
      }
    }
    for (size_t pi = 0; pi < pieces.size(); ++pi) drain(pi);
    release(bufs.size());
  }
  release(chunk.size());
  chunk = {};
  fine_piece = {};
  if (owned) owned->reset();  // the spill is no longer needed: free its disk space

  // (c) Each piece on its own; its top sample goes to `tops`.
  PointFile tops(temp_name("tops"));
  for (const Piece& pc : pieces) build_region(nullptr, *part, pc.first, pc.count, pc.node, &tops);
  part.reset();

  // (d) The levels between the region's top and its pieces, from the pieces' samples: each
  // upper node takes one point per cell, the rest return to the piece tops they came from.
  const size_t t = size_t(tops.size());
  std::vector<LodPoint> a(t), b(t);
  hold(2 * t);
  tops.read(0, t, a.data());
  shuffle(a, cube_seed(top));
  split(a, b, 0, t, node, true, top_sink, node);
  release(2 * t);
}

}  // namespace ffvo::map::lod
