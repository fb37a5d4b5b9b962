// Flat binary files of LodPoint records for the LOD builder: spills, partitions and piece tops.
// Appends are buffered; a write error (a full disk) is an ffvo::Error naming the file; the file
// is removed when the object dies, so an interrupted build leaves nothing behind.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/map/lod_octree.h"

namespace ffvo::map::lod {

class PointFile {
 public:
  // Creates (truncates) `path`. keep = true: not removed on destruction (points.bin).
  explicit PointFile(std::string path, size_t buffer_points = 1 << 16, bool keep = false);
  ~PointFile();
  PointFile(const PointFile&) = delete;
  PointFile& operator=(const PointFile&) = delete;

  void append(const LodPoint* p, size_t n);
  void flush();
  // Writes at a point index, unbuffered (the partition pass fills ranges out of order).
  void write_at(uint64_t index, const LodPoint* p, size_t n);
  // Reads points [index, index + n) into `out` (flushes first).
  void read(uint64_t index, size_t n, LodPoint* out);
  void sync();  // flush + fsync
  uint64_t size() const { return size_; }  // points appended (or the end of write_at ranges)
  const std::string& path() const { return path_; }
  size_t buffer_capacity() const { return cap_; }

 private:
  std::string path_;
  int fd_ = -1;
  bool keep_;
  size_t cap_;
  std::vector<LodPoint> buf_;
  uint64_t size_ = 0, flushed_ = 0;
};

// Removes a folder and the plain files in it (the builder's folders hold nothing else);
// errors are ignored: it runs on cleanup paths.
void remove_flat_dir(const std::string& dir);

}  // namespace ffvo::map::lod
