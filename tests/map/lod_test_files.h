// Files and errors for the LOD tests (test_lod_octree.cpp, test_lod_cloud.cpp): per-process
// scratch paths in the build folder, a folder removed with its files, a whole file read, the
// message of the ffvo::Error a call throws.
#pragma once
#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "ffvo/runtime/error.h"

namespace lod_test {

inline std::string temp_path(const std::string& prefix, const std::string& name) {
  return std::string(FFVO_BINARY_DIR) + "/" + prefix + std::to_string(getpid()) + "_" + name;
}

// The LOD folders hold files only (no subfolders).
inline void remove_tree(const std::string& dir) {
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      std::string n = e->d_name;
      if (n != "." && n != "..") std::remove((dir + "/" + n).c_str());
    }
    closedir(d);
  }
  rmdir(dir.c_str());
}

inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

// The ffvo::Error message `f` throws, or "" when it throws none.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ffvo::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace lod_test
