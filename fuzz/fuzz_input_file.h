// Gives a fuzz input a path (the readers take paths): an anonymous in-memory file, reached as
// /proc/self/fd/N, so the fuzzer never touches the disk.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include <sys/mman.h>
#include <unistd.h>

class FuzzInputFile {
 public:
  FuzzInputFile(const uint8_t* data, size_t n) {
    fd_ = ::memfd_create("ffvo_fuzz", MFD_CLOEXEC);
    if (fd_ < 0) return;
    size_t done = 0;
    while (done < n) {
      ssize_t w = ::write(fd_, data + done, n - done);
      if (w <= 0) break;
      done += size_t(w);
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~FuzzInputFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};
