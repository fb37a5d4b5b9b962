// PLY's scalar property types, in both spellings ("uchar" / "uint8", "float" / "float32", ...):
// one table for the cloud reader's header checks (cloud_io.cpp) and the LOD builder's
// streaming PLY reader (lod_cloud.cpp).
#pragma once
#include <string>

namespace ffvo::map {

enum class PlyScalar { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

struct PlyType {
  PlyScalar scalar = PlyScalar::kF32;
  int bytes = 0;
};

// False (t untouched) when `name` is not a PLY scalar type, e.g. "list" or a typo.
bool parse_ply_type(const std::string& name, PlyType* t);

}  // namespace ffvo::map
