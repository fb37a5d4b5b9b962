// Writing files so that no run loses what it already wrote: data goes to "<path>.tmp.<pid>",
// is flushed and fsync'ed, and is renamed over <path> only when complete. A failed write
// (a full disk, say) removes the temporary and throws ffvo::Error naming the path.
#pragma once
#include <cstddef>
#include <string>

namespace ffvo {

class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();  // not committed: the temporary is removed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t n);
  void write(const std::string& s) { write(s.data(), s.size()); }
  void commit();  // flush, fsync, rename; throws on failure
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_;
  int fd_ = -1;
};

// Whole-file convenience.
void write_file_atomic(const std::string& path, const void* data, size_t n);
inline void write_file_atomic(const std::string& path, const std::string& s) {
  write_file_atomic(path, s.data(), s.size());
}

// Makes the directory and its parents; throws ffvo::Error naming the path on failure.
void make_dirs(const std::string& path);

// Removes the temporaries ("<name>.tmp.<pid>") that a writer killed mid-write (SIGKILL, power
// loss) left in `dir`; those of a process that is still alive, other than this one, are kept.
// Returns how many were removed. A missing folder removes nothing.
int remove_stale_temporaries(const std::string& dir);

}  // namespace ffvo
