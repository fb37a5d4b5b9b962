#include "ply_types.h"

namespace ffvo::map {

bool parse_ply_type(const std::string& name, PlyType* t) {
  struct Entry {
    const char* name;
    const char* alias;
    PlyScalar scalar;
    int bytes;
  };
  static const Entry kTypes[] = {{"char", "int8", PlyScalar::kI8, 1},      {"uchar", "uint8", PlyScalar::kU8, 1},
                                 {"short", "int16", PlyScalar::kI16, 2},   {"ushort", "uint16", PlyScalar::kU16, 2},
                                 {"int", "int32", PlyScalar::kI32, 4},     {"uint", "uint32", PlyScalar::kU32, 4},
                                 {"float", "float32", PlyScalar::kF32, 4}, {"double", "float64", PlyScalar::kF64, 8}};
  for (const Entry& e : kTypes)
    if (name == e.name || name == e.alias) {
      *t = {e.scalar, e.bytes};
      return true;
    }
  return false;
}

}  // namespace ffvo::map
