// A whole file mapped read-only (open, fstat, mmap PROT_READ + MAP_PRIVATE). The one way the
// runtime reads big inputs: weight blobs and safetensors checkpoints are never copied.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace ffvo {

class MappedFile {
 public:
  MappedFile() = default;
  // Throws ffvo::Error "<path>: cannot open: No such file or directory", "<path>: is a
  // directory, not a file", ... An empty file maps to data() == nullptr, size() == 0.
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  MappedFile(MappedFile&& o) noexcept;
  MappedFile& operator=(MappedFile&& o) noexcept;

  const std::string& path() const { return path_; }
  const uint8_t* data() const { return data_; }
  uint64_t size() const { return size_; }

  // Access-pattern hints; failures are ignored (they are only hints).
  void advise_sequential() const;
  void advise_willneed() const;
  // MADV_DONTNEED on the pages fully inside [offset, offset + n).
  void advise_dontneed(uint64_t offset, uint64_t n) const;

 private:
  void reset();
  std::string path_;
  const uint8_t* data_ = nullptr;
  uint64_t size_ = 0;
};

}  // namespace ffvo
