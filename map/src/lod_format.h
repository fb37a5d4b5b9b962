// The on-disk layout of a LOD folder (ffvo/map/lod_octree.h), shared by the reader and the
// builder so that the two can never disagree. All integers and floats little-endian.
//
// hierarchy.bin:
//   header, 104 bytes:
//     0  char[8]  magic "FFVOLOD1"
//     8  u32      format version (kLodVersion)
//    12  u32      bytes per node record (kLodNodeBytes)
//    16  u64      node count
//    24  u64      point count
//    32  f64[3]   origin of the root cube     56  f64 edge of the root cube
//    64  f32[3]   tight lower bound           76  f32[3] tight upper bound
//    88  u32      grid                        92  u32 levels (deepest level + 1)
//    96  u32      flags: bit 0 colour, bit 1 confidence                100 u32 zero
//   node records, 48 bytes each, in index order (nodes[0] the root; every node's children
//   are consecutive and come after it):
//     0 u8 level, 1 u8 child mask, 2 u16 zero, 4 u32 first child, 8 u32[3] key,
//    20 u32 count, 24 u64 offset (points), 32 u64 checksum, 40 u64 subtree points
//   trailer: u64 checksum of every byte before it.
// points.bin: the LodPoint records, 16 bytes each, exactly `point count` of them.
// lod.json: format name, version and the same figures, for people; the reader checks it.
//
// Checksums are CRC-32C (the runtime's, hardware-accelerated), widened to 64 bits with the
// upper half zero: a node is verified on every read, so the cost per byte matters.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/map/lod_octree.h"
#include "ffvo/runtime/json.h"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the LOD files are written as this machine's memory: a little-endian host is assumed"
#endif

namespace ffvo::map::lod {

constexpr char kMagic[8] = {'F', 'F', 'V', 'O', 'L', 'O', 'D', '1'};
constexpr uint32_t kLodVersion = 1;
constexpr size_t kHeaderBytes = 104;
constexpr size_t kLodNodeBytes = 48;
constexpr size_t kTrailerBytes = 8;
constexpr const char* kFormatName = "ffvo-lod";
constexpr const char* kJsonName = "lod.json";
constexpr const char* kHierarchyName = "hierarchy.bin";
constexpr const char* kPointsName = "points.bin";
constexpr uint32_t kMaxLevel = 30;  // keys stay in u32, octants in a u32 fixed-point coordinate

uint64_t checksum(const void* data, size_t n);

// The whole hierarchy.bin.
std::vector<uint8_t> encode_hierarchy(const LodInfo& info, const std::vector<LodNode>& nodes);
// Parses hierarchy.bin bytes; every problem is an ffvo::Error naming `path` (bad magic,
// another version, truncated, trailing bytes, checksum). The node graph is not checked here.
void decode_hierarchy(const uint8_t* data, size_t n, const std::string& path, LodInfo& info,
                      std::vector<LodNode>& nodes);
// Throws ffvo::Error naming `path` when the node graph is not a tree as the format defines
// (children in range and after their parent, levels and keys consistent with the parent,
// every node but the root somebody's child exactly once, subtree counts summing, the nodes'
// point ranges tiling [0, points) with no gap or overlap).
void check_hierarchy(const LodInfo& info, const std::vector<LodNode>& nodes, const std::string& path);

std::string encode_json(const LodInfo& info, const std::vector<LodNode>& nodes);
// Parses lod.json and checks the format name (else "not a LOD folder") and the version.
Json parse_json(const std::string& text, const std::string& path);
// Checks that lod.json's figures agree with the hierarchy's.
void check_json_figures(const Json& j, const std::string& path, const LodInfo& info, size_t nodes);
// Whether `dir` holds a lod.json naming this format (any version): what the builder accepts
// to replace.
bool looks_like_lod_folder(const std::string& dir);

}  // namespace ffvo::map::lod
