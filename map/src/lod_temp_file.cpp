#include "lod_temp_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "ffvo/runtime/error.h"

namespace ffvo::map::lod {

PointFile::PointFile(std::string path, size_t buffer_points, bool keep)
    : path_(std::move(path)), keep_(keep), cap_(std::max<size_t>(buffer_points, 1)) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw file_error(path_, std::string("cannot create: ") + std::strerror(errno));
}

PointFile::~PointFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!keep_) ::unlink(path_.c_str());
}

void PointFile::write_at(uint64_t index, const LodPoint* p, size_t n) {
  const char* src = reinterpret_cast<const char*>(p);
  size_t bytes = n * sizeof(LodPoint);
  off_t off = off_t(index * sizeof(LodPoint));
  while (bytes > 0) {
    ssize_t w = ::pwrite(fd_, src, bytes, off);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw file_error(path_, std::string("write failed: ") + std::strerror(errno));
    src += w;
    off += w;
    bytes -= size_t(w);
  }
  size_ = std::max<uint64_t>(size_, index + n);
  flushed_ = std::max<uint64_t>(flushed_, index + n);
}

void PointFile::flush() {
  if (buf_.empty()) return;
  const uint64_t at = flushed_;
  std::vector<LodPoint> out;
  out.swap(buf_);
  write_at(at, out.data(), out.size());
  out.clear();
  buf_.swap(out);  // keep the capacity
}

void PointFile::append(const LodPoint* p, size_t n) {
  if (buf_.capacity() < cap_) buf_.reserve(cap_);
  while (n > 0) {
    const size_t take = std::min(n, cap_ - buf_.size());
    buf_.insert(buf_.end(), p, p + take);
    size_ += take;
    p += take;
    n -= take;
    if (buf_.size() == cap_) flush();
  }
}

void PointFile::read(uint64_t index, size_t n, LodPoint* out) {
  flush();
  char* dst = reinterpret_cast<char*>(out);
  size_t bytes = n * sizeof(LodPoint);
  off_t off = off_t(index * sizeof(LodPoint));
  while (bytes > 0) {
    ssize_t r = ::pread(fd_, dst, bytes, off);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0)
      throw file_error(path_, r == 0 ? std::string("ends early") : std::string("read failed: ") + std::strerror(errno));
    dst += r;
    off += r;
    bytes -= size_t(r);
  }
}

void PointFile::sync() {
  flush();
  if (::fsync(fd_) != 0) throw file_error(path_, std::string("cannot finish writing: ") + std::strerror(errno));
}

void remove_flat_dir(const std::string& dir) {
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name != "." && name != "..") ::unlink((dir + "/" + name).c_str());
    }
    ::closedir(d);
  }
  ::rmdir(dir.c_str());
}

}  // namespace ffvo::map::lod
