// libFuzzer target: the LOD folder reader (map::LodOctree, what `ffvo render --lod` and
// `ffvo view --lod` open: lod.json, hierarchy.bin, points.bin). One input packs a folder:
//   u32 json bytes, u32 hierarchy bytes, the lod.json text, the hierarchy.bin bytes, and the
//   rest is points.bin
// (a shorter input gives empty files). Each input is tried as given and with its checksums
// recomputed (the hierarchy's trailer, then every node's checksum over its bytes when they lie
// inside points.bin), so that mutations reach the node-graph checks and the node reads instead
// of stopping at a checksum. Any folder must open or give an ffvo::Error; one that opens must
// satisfy the format (root first, children after their parent, subtree counts summing, point
// ranges inside points.bin) and each node must read exactly its count of points or give an
// ffvo::Error.
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "ffvo/map/lod_octree.h"
#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"
#include "fuzz_scratch_dir.h"

namespace {

constexpr size_t kHeader = 104, kNode = 48;

void write(const std::string& path, const uint8_t* p, size_t n) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(p), std::streamsize(n));
}

uint64_t get64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

// Node checksums over points.bin (where the node's range fits), then the hierarchy trailer.
void fix_checksums(std::vector<uint8_t>& h, const std::vector<uint8_t>& pts) {
  if (h.size() < kHeader + 8) return;
  const uint64_t count = get64(&h[16]);
  for (uint64_t i = 0; i < count && kHeader + (i + 1) * kNode + 8 <= h.size(); ++i) {
    uint8_t* r = &h[kHeader + i * kNode];
    uint32_t n;
    std::memcpy(&n, r + 20, 4);
    const uint64_t off = get64(r + 24);
    if (off > pts.size() / 16 || n > pts.size() / 16 - off) continue;
    const uint64_t crc = ffvo::crc32c(pts.data() + off * 16, size_t(n) * 16);
    std::memcpy(r + 32, &crc, 8);
  }
  const uint64_t crc = ffvo::crc32c(h.data(), h.size() - 8);
  std::memcpy(&h[h.size() - 8], &crc, 8);
}

void try_folder(const std::string& dir) {
  try {
    ffvo::map::LodOctree t(dir);
    const std::vector<ffvo::map::LodNode>& nodes = t.nodes();
    const ffvo::map::LodInfo& info = t.info();
    if (nodes.empty() || nodes[0].level != 0 || nodes[0].subtree_points != info.points) std::abort();
    for (size_t i = 0; i < nodes.size(); ++i) {
      const ffvo::map::LodNode& n = nodes[i];
      uint64_t sum = n.count;
      const int kids = __builtin_popcount(n.child_mask);
      if (kids && (n.first_child <= i || n.first_child + size_t(kids) > nodes.size())) std::abort();
      for (int k = 0; k < kids; ++k) {
        const ffvo::map::LodNode& c = nodes[n.first_child + size_t(k)];
        if (c.level != n.level + 1) std::abort();
        sum += c.subtree_points;
      }
      if (sum != n.subtree_points || n.offset + n.count > info.points) std::abort();
      std::array<double, 3> lo, hi;
      ffvo::map::lod_node_bounds(info, n, lo, hi);
      if (!(ffvo::map::lod_node_spacing(info, n) > 0)) std::abort();
    }
    std::vector<ffvo::map::LodPoint> out;
    for (size_t i = 0; i < nodes.size() && i < 4096; ++i) {
      out.clear();
      try {
        t.read_node(i, out);
        if (out.size() != nodes[i].count) std::abort();
      } catch (const ffvo::Error&) {
        if (!out.empty()) std::abort();  // a failed read appends nothing
      }
    }
  } catch (const ffvo::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static FuzzScratchDir scratch;
  if (!scratch.ok()) return 0;
  uint32_t jn = 0, hn = 0;
  if (size >= 8) {
    std::memcpy(&jn, data, 4);
    std::memcpy(&hn, data + 4, 4);
  }
  const size_t body = size >= 8 ? size - 8 : 0;
  const uint8_t* p = data + (size >= 8 ? 8 : size);
  jn = uint32_t(std::min<size_t>(jn, body));
  hn = uint32_t(std::min<size_t>(hn, body - jn));
  const std::vector<uint8_t> json(p, p + jn);
  std::vector<uint8_t> hier(p + jn, p + jn + hn);
  const std::vector<uint8_t> pts(p + jn + hn, p + body);
  const std::string& dir = scratch.path();
  write(dir + "/lod.json", json.data(), json.size());
  write(dir + "/hierarchy.bin", hier.data(), hier.size());
  write(dir + "/points.bin", pts.data(), pts.size());
  try_folder(dir);
  fix_checksums(hier, pts);
  write(dir + "/hierarchy.bin", hier.data(), hier.size());
  try_folder(dir);
  return 0;
}
