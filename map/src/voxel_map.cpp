// The grid is an open-addressing hash table (linear probing, power-of-two capacity, at most 3/4
// full) from packed voxel coordinates to an index into fixed-size blocks of voxel records.
// Blocks never move, so growth costs one table rehash (12 bytes a slot), never a copy of the
// voxels; a voxel costs 36 bytes plus 16-32 bytes of table.
#include "ffvo/map/voxel_map.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo::map {

namespace {

constexpr int kAxisBits = 21;
constexpr int64_t kAxisHalf = int64_t(1) << (kAxisBits - 1);
constexpr uint64_t kEmpty = ~uint64_t(0);
constexpr size_t kBlockBits = 16;  // 65536 voxels (2.3 MB) a block
constexpr size_t kBlockSize = size_t(1) << kBlockBits;

struct Voxel {
  float pos[3];
  float rgb[3];
  float conf;
  uint32_t count;
  int32_t first_frame;
};

inline uint64_t mix(uint64_t k) {  // splitmix64 finaliser: neighbouring voxels spread out
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  k ^= k >> 31;
  return k;
}

}  // namespace

struct VoxelMap::Table {
  std::vector<uint64_t> keys;
  std::vector<uint32_t> slots;   // index into the voxel blocks
  std::vector<std::unique_ptr<Voxel[]>> blocks;
  size_t count = 0;

  Voxel& voxel(uint32_t i) { return blocks[i >> kBlockBits][i & (kBlockSize - 1)]; }
  const Voxel& voxel(uint32_t i) const { return blocks[i >> kBlockBits][i & (kBlockSize - 1)]; }

  void rehash(size_t capacity) {
    std::vector<uint64_t> old_keys(capacity, kEmpty);
    std::vector<uint32_t> old_slots(capacity, 0);
    old_keys.swap(keys);
    old_slots.swap(slots);
    const size_t mask = capacity - 1;
    for (size_t i = 0; i < old_keys.size(); ++i) {
      if (old_keys[i] == kEmpty) continue;
      size_t h = mix(old_keys[i]) & mask;
      while (keys[h] != kEmpty) h = (h + 1) & mask;
      keys[h] = old_keys[i];
      slots[h] = old_slots[i];
    }
  }

  // The voxel for `key`, created (zeroed) when new.
  Voxel& find_or_insert(uint64_t key) {
    if (keys.empty()) rehash(1 << 16);
    if ((count + 1) * 4 > keys.size() * 3) rehash(keys.size() * 2);
    const size_t mask = keys.size() - 1;
    size_t h = mix(key) & mask;
    while (keys[h] != kEmpty) {
      if (keys[h] == key) return voxel(slots[h]);
      h = (h + 1) & mask;
    }
    if (count >= (size_t(1) << 32) - 1) throw Error("voxel map: more than 2^32 voxels");
    const uint32_t index = uint32_t(count++);
    if ((index >> kBlockBits) >= blocks.size()) blocks.emplace_back(new Voxel[kBlockSize]);
    keys[h] = key;
    slots[h] = index;
    Voxel& v = voxel(index);
    v = Voxel{{0, 0, 0}, {0, 0, 0}, 0, 0, 0};
    return v;
  }
};

VoxelMap::VoxelMap(double voxel_size, FilterOptions filter)
    : voxel_size_(voxel_size), filter_(filter), table_(new Table) {
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw Error("voxel map: voxel size must be a positive number, got " +
                std::to_string(voxel_size));
}

VoxelMap::~VoxelMap() = default;

void VoxelMap::add_point(const Eigen::Vector3f& p, const uint8_t rgb[3], float conf,
                         int32_t frame) {
  int64_t c[3];
  for (int a = 0; a < 3; ++a) {
    const double v = std::floor(double(p[a]) / voxel_size_);
    if (!(v >= -double(kAxisHalf) && v < double(kAxisHalf)))
      throw Error("voxel map: point (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                  ", " + std::to_string(p.z()) + ") of frame " + std::to_string(frame) +
                  " is outside the grid's range (+-2^20 voxels from the origin)");
    c[a] = int64_t(v) + kAxisHalf;
  }
  const uint64_t key = (uint64_t(c[0]) << (2 * kAxisBits)) | (uint64_t(c[1]) << kAxisBits) |
                       uint64_t(c[2]);
  Voxel& v = table_->find_or_insert(key);
  if (v.count == 0) v.first_frame = frame;
  ++v.count;
  const float inv = 1.0f / float(v.count);
  for (int a = 0; a < 3; ++a) {
    v.pos[a] += (p[a] - v.pos[a]) * inv;
    v.rgb[a] += (float(rgb[a]) - v.rgb[a]) * inv;
  }
  v.conf += (conf - v.conf) * inv;
  stats_.voxels = table_->count;
}

void VoxelMap::add_frame(const PointMapView& m) {
  check_point_map(m, "frame " + std::to_string(m.frame));
  const std::vector<uint8_t> keep = keep_mask(m, filter_);
  const Eigen::Matrix3d r = m.cam_to_world.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = m.cam_to_world.topRightCorner<3, 1>();
  static const uint8_t kGrey[3] = {160, 160, 160};
  const size_t n = size_t(m.width) * m.height;
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    const float* lp = m.local_points + i * 3;
    const Eigen::Vector3d w = r * Eigen::Vector3d(lp[0], lp[1], lp[2]) + t;
    add_point(w.cast<float>(), m.rgb ? m.rgb + i * 3 : kGrey, sigmoid(m.conf_logits[i]), m.frame);
    ++stats_.points_fused;
  }
  stats_.pixels += n;
  ++stats_.frames;
}

void VoxelMap::add_chunk(const std::vector<PointMapView>& frames) {
  for (const PointMapView& f : frames) add_frame(f);
}

Cloud VoxelMap::extract(uint32_t min_count) const {
  Cloud out;
  size_t n = 0;
  for (size_t i = 0; i < table_->count; ++i) n += table_->voxel(uint32_t(i)).count >= min_count;
  out.reserve(n);
  for (size_t i = 0; i < table_->count; ++i) {
    const Voxel& v = table_->voxel(uint32_t(i));
    if (v.count < min_count) continue;
    out.positions.emplace_back(v.pos[0], v.pos[1], v.pos[2]);
    std::array<uint8_t, 3> c;
    for (int a = 0; a < 3; ++a) c[a] = uint8_t(std::lround(std::min(255.0f, std::max(0.0f, v.rgb[a]))));
    out.colors.push_back(c);
    out.confidence.push_back(v.conf);
    out.frame.push_back(v.first_frame);
  }
  return out;
}

size_t VoxelMap::memory_bytes() const {
  return table_->keys.capacity() * sizeof(uint64_t) + table_->slots.capacity() * sizeof(uint32_t) +
         table_->blocks.size() * kBlockSize * sizeof(Voxel);
}

}  // namespace ffvo::map
