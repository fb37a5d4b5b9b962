#include "lod_format.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

namespace ffvo::map::lod {

namespace {

template <class T>
void put(std::vector<uint8_t>& b, T v) {
  const size_t at = b.size();
  b.resize(at + sizeof(T));
  std::memcpy(b.data() + at, &v, sizeof(T));
}

template <class T>
T get(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

std::string node_name(size_t i, const LodNode& n) {
  return "node " + std::to_string(i) + " (level " + std::to_string(n.level) + ")";
}

}  // namespace

uint64_t checksum(const void* data, size_t n) { return crc32c(data, n); }

std::vector<uint8_t> encode_hierarchy(const LodInfo& info, const std::vector<LodNode>& nodes) {
  std::vector<uint8_t> b;
  b.reserve(kHeaderBytes + nodes.size() * kLodNodeBytes + kTrailerBytes);
  b.resize(sizeof kMagic);
  std::memcpy(b.data(), kMagic, sizeof kMagic);
  put<uint32_t>(b, kLodVersion);
  put<uint32_t>(b, uint32_t(kLodNodeBytes));
  put<uint64_t>(b, nodes.size());
  put<uint64_t>(b, info.points);
  for (double v : info.origin) put<double>(b, v);
  put<double>(b, info.size);
  for (float v : info.lo) put<float>(b, v);
  for (float v : info.hi) put<float>(b, v);
  put<uint32_t>(b, info.grid);
  put<uint32_t>(b, info.levels);
  put<uint32_t>(b, (info.has_colour ? 1u : 0u) | (info.has_confidence ? 2u : 0u));
  put<uint32_t>(b, 0);
  for (const LodNode& n : nodes) {
    put<uint8_t>(b, n.level);
    put<uint8_t>(b, n.child_mask);
    put<uint16_t>(b, 0);
    put<uint32_t>(b, n.first_child);
    for (uint32_t k : n.key) put<uint32_t>(b, k);
    put<uint32_t>(b, n.count);
    put<uint64_t>(b, n.offset);
    put<uint64_t>(b, n.checksum);
    put<uint64_t>(b, n.subtree_points);
  }
  put<uint64_t>(b, checksum(b.data(), b.size()));
  return b;
}

void decode_hierarchy(const uint8_t* p, size_t n, const std::string& path, LodInfo& info,
                      std::vector<LodNode>& nodes) {
  if (n < 8 || std::memcmp(p, kMagic, 7) != 0)
    throw file_error(path, "not an FFVO LOD hierarchy (bad magic)");
  if (n < kHeaderBytes + kTrailerBytes)
    throw file_error(path, "truncated: " + std::to_string(n) + " bytes, shorter than the header");
  const uint32_t version = get<uint32_t>(p + 8);
  if (p[7] != kMagic[7] || version != kLodVersion)
    throw file_error(path, "LOD format version " + std::to_string(version) +
                               ", this build reads version " + std::to_string(kLodVersion));
  if (get<uint32_t>(p + 12) != kLodNodeBytes)
    throw file_error(path, "node records of " + std::to_string(get<uint32_t>(p + 12)) +
                               " bytes, expected " + std::to_string(kLodNodeBytes));
  const uint64_t count = get<uint64_t>(p + 16);
  const uint64_t max_nodes = (n - kHeaderBytes - kTrailerBytes) / kLodNodeBytes;
  const uint64_t want = count <= max_nodes ? kHeaderBytes + count * kLodNodeBytes + kTrailerBytes : 0;
  if (count > max_nodes || want > n)
    throw file_error(path, "truncated: " + std::to_string(n) + " bytes for " +
                               std::to_string(count) + " nodes");
  if (want < n)
    throw file_error(path, std::to_string(n - want) + " bytes after the last node (damaged file)");
  if (get<uint64_t>(p + n - kTrailerBytes) != checksum(p, n - kTrailerBytes))
    throw file_error(path, "checksum mismatch (damaged file)");
  info = LodInfo{};
  info.points = get<uint64_t>(p + 24);
  for (int a = 0; a < 3; ++a) info.origin[a] = get<double>(p + 32 + 8 * a);
  info.size = get<double>(p + 56);
  for (int a = 0; a < 3; ++a) info.lo[a] = get<float>(p + 64 + 4 * a);
  for (int a = 0; a < 3; ++a) info.hi[a] = get<float>(p + 76 + 4 * a);
  info.grid = get<uint32_t>(p + 88);
  info.levels = get<uint32_t>(p + 92);
  const uint32_t flags = get<uint32_t>(p + 96);
  info.has_colour = flags & 1u;
  info.has_confidence = flags & 2u;
  if (!(info.size > 0) || !std::isfinite(info.size) || info.grid == 0 ||
      !std::isfinite(info.origin[0]) || !std::isfinite(info.origin[1]) ||
      !std::isfinite(info.origin[2]))
    throw file_error(path, "invalid root cube or grid");
  nodes.resize(count);
  const uint8_t* r = p + kHeaderBytes;
  for (LodNode& nd : nodes) {
    nd.level = r[0];
    nd.child_mask = r[1];
    nd.first_child = get<uint32_t>(r + 4);
    for (int a = 0; a < 3; ++a) nd.key[a] = get<uint32_t>(r + 8 + 4 * a);
    nd.count = get<uint32_t>(r + 20);
    nd.offset = get<uint64_t>(r + 24);
    nd.checksum = get<uint64_t>(r + 32);
    nd.subtree_points = get<uint64_t>(r + 40);
    r += kLodNodeBytes;
  }
}

void check_hierarchy(const LodInfo& info, const std::vector<LodNode>& nodes, const std::string& path) {
  auto bad = [&](const std::string& what) {
    return file_error(path, "inconsistent node graph: " + what);
  };
  if (nodes.empty()) throw bad("no nodes");
  const LodNode& root = nodes[0];
  if (root.level != 0 || root.key[0] || root.key[1] || root.key[2]) throw bad("node 0 is not the root");
  std::vector<uint8_t> seen(nodes.size(), 0);
  uint32_t deepest = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const LodNode& n = nodes[i];
    if (n.level > kMaxLevel) throw bad(node_name(i, n) + ": level above " + std::to_string(kMaxLevel));
    for (int a = 0; a < 3; ++a)
      if (uint64_t(n.key[a]) >> n.level) throw bad(node_name(i, n) + ": key outside its level");
    deepest = std::max<uint32_t>(deepest, n.level);
    uint64_t sum = n.count;
    if (n.child_mask) {
      const int kids = __builtin_popcount(n.child_mask);
      if (n.first_child <= i || uint64_t(n.first_child) + kids > nodes.size())
        throw bad(node_name(i, n) + ": child indices out of range");
      int k = 0;
      for (int oct = 0; oct < 8; ++oct) {
        if (!(n.child_mask & (1u << oct))) continue;
        const size_t ci = n.first_child + k++;
        const LodNode& c = nodes[ci];
        const uint32_t want[3] = {2 * n.key[0] + ((oct >> 2) & 1), 2 * n.key[1] + ((oct >> 1) & 1),
                                  2 * n.key[2] + (oct & 1)};
        if (c.level != n.level + 1 || c.key[0] != want[0] || c.key[1] != want[1] || c.key[2] != want[2])
          throw bad(node_name(ci, c) + " is not octant " + std::to_string(oct) + " of " + node_name(i, n));
        if (seen[ci]++) throw bad(node_name(ci, c) + " has two parents");
        sum += c.subtree_points;
      }
    } else if (n.first_child != 0) {
      throw bad(node_name(i, n) + ": a leaf with a first child");
    }
    if (sum != n.subtree_points)
      throw bad(node_name(i, n) + ": subtree_points " + std::to_string(n.subtree_points) +
                " but its points and its children's sum to " + std::to_string(sum));
  }
  for (size_t i = 1; i < nodes.size(); ++i)
    if (!seen[i]) throw bad(node_name(i, nodes[i]) + " is nobody's child");
  if (root.subtree_points != info.points)
    throw bad("the root holds " + std::to_string(root.subtree_points) + " points, the header says " +
              std::to_string(info.points));
  if (info.levels != deepest + 1)
    throw bad("levels " + std::to_string(info.levels) + ", the deepest node is at level " +
              std::to_string(deepest));
  // Each point stored once: the nodes' ranges must tile points.bin.
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  ranges.reserve(nodes.size());
  for (const LodNode& n : nodes)
    if (n.count) ranges.emplace_back(n.offset, n.count);
  std::sort(ranges.begin(), ranges.end());
  uint64_t at = 0;
  for (const auto& r : ranges) {
    if (r.first != at) throw bad("node point ranges overlap or leave a gap at point " + std::to_string(at));
    at += r.second;
  }
  if (at != info.points) throw bad("node point ranges do not cover every point");
}

std::string encode_json(const LodInfo& info, const std::vector<LodNode>& nodes) {
  Json j = Json::object();
  j["format"] = kFormatName;
  j["version"] = kLodVersion;
  j["points"] = (unsigned long long)info.points;
  j["nodes"] = (unsigned long long)nodes.size();
  j["levels"] = info.levels;
  j["grid"] = info.grid;
  Json origin = Json::array();
  for (double v : info.origin) origin.push_back(v);
  j["cube_origin"] = origin;
  j["cube_size"] = info.size;
  Json lo = Json::array(), hi = Json::array();
  for (int a = 0; a < 3; ++a) {
    lo.push_back(info.lo[a]);
    hi.push_back(info.hi[a]);
  }
  j["bounds_lo"] = lo;
  j["bounds_hi"] = hi;
  j["has_colour"] = info.has_colour;
  j["has_confidence"] = info.has_confidence;
  j["point_bytes"] = 16;
  j["files"] = "hierarchy.bin: nodes (ffvo map/src/lod_format.h); points.bin: x y z f32, r g b confidence u8";
  return j.dump(2) + "\n";
}

namespace {
// A member of lod.json, its type errors naming the file.
int64_t json_int(const Json& j, const char* key, const std::string& path) {
  try {
    return j.get_int(key);
  } catch (const Error& e) {
    throw file_error(path, e.what());
  }
}
}  // namespace

Json parse_json(const std::string& text, const std::string& path) {
  Json j = Json::parse(text, path);
  const Json* fmt = j.find("format");
  if (!j.is_object() || !fmt || !fmt->is_string() || fmt->as_string() != kFormatName)
    throw file_error(path, std::string("not a LOD folder's description (no \"format\": \"") +
                               kFormatName + "\")");
  const int64_t version = json_int(j, "version", path);
  if (version != kLodVersion)
    throw file_error(path, "LOD format version " + std::to_string(version) +
                               ", this build reads version " + std::to_string(kLodVersion));
  return j;
}

void check_json_figures(const Json& j, const std::string& path, const LodInfo& info, size_t nodes) {
  if (uint64_t(json_int(j, "points", path)) != info.points || uint64_t(json_int(j, "nodes", path)) != nodes ||
      json_int(j, "levels", path) != info.levels || json_int(j, "grid", path) != info.grid)
    throw file_error(path, "disagrees with hierarchy.bin (points, nodes, levels or grid)");
}

bool looks_like_lod_folder(const std::string& dir) {
  std::ifstream f(dir + "/" + kJsonName, std::ios::binary);
  if (!f) return false;
  std::stringstream ss;
  ss << f.rdbuf();
  try {
    const Json j = Json::parse(ss.str(), dir + "/" + kJsonName);
    const Json* fmt = j.find("format");
    return fmt && fmt->is_string() && fmt->as_string() == kFormatName;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace ffvo::map::lod
