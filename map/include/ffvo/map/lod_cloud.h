// Feeding a LodBuilder (ffvo/map/lod_octree.h) from the map's own types and files: a Cloud in
// memory, or a binary PLY streamed vertex batch by vertex batch so that a LOD of a cloud far
// larger than memory can be built (`ffvo map lod huge.ply`). Other files (PCD, ASCII PLY) go
// through read_cloud (Open3D), which holds the whole cloud.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "ffvo/map/cloud.h"
#include "ffvo/map/lod_octree.h"

namespace ffvo::map {

// Adds every point: confidence [0, 1] -> 0..255 (rounded; 0 without confidences), colours as
// they are, mid grey without (and the builder told the cloud has none). Throws ffvo::Error
// naming `what` for a non-finite point (check_cloud).
void add_cloud(LodBuilder& builder, const Cloud& cloud, const std::string& what = "cloud");

// Whether `path` starts with a binary little-endian PLY header (what add_ply_streaming reads).
bool is_binary_le_ply(const std::string& path);

// Streams the vertex element of a binary little-endian PLY into `builder`, `batch` vertices
// at a time: properties in any order, of any scalar type (char .. double); x y z required,
// red green blue (0..255 integers, or 0..1 floats) and confidence (0..1 floats, or 0..255
// integers) optional. Returns the vertex count. Throws ffvo::Error naming `path` for a missing
// or unreadable file, a header this reader does not take, data shorter than the header says,
// or a non-finite vertex (its index).
uint64_t add_ply_streaming(LodBuilder& builder, const std::string& path, size_t batch = size_t(1) << 20);

}  // namespace ffvo::map
