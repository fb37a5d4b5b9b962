// The LOD folder reader: checks everything once at open (lod.json, the hierarchy's checksum and
// node graph, points.bin's size), then reads nodes with pread and verifies each node's checksum.
#include "ffvo/map/lod_octree.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "ffvo/runtime/error.h"
#include "lod_format.h"

namespace ffvo::map {

void lod_node_bounds(const LodInfo& info, const LodNode& n, std::array<double, 3>& lo,
                     std::array<double, 3>& hi) {
  const double edge = info.size / double(uint64_t(1) << n.level);
  for (int a = 0; a < 3; ++a) {
    lo[a] = info.origin[a] + edge * double(n.key[a]);
    hi[a] = lo[a] + edge;
  }
}

double lod_node_spacing(const LodInfo& info, const LodNode& n) {
  return info.size / double(uint64_t(1) << n.level) / double(info.grid);
}

namespace {

std::string read_small_file(const std::string& path, const std::string& missing_what) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw file_error(path, missing_what);
  std::stringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw file_error(path, "cannot read");
  return ss.str();
}

}  // namespace

LodOctree::LodOctree(const std::string& dir) : dir_(dir) {
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0)
    throw file_error(dir, std::string("cannot open the LOD folder: ") + std::strerror(errno));
  if (!S_ISDIR(st.st_mode)) throw file_error(dir, "not a LOD folder (not a folder)");
  const std::string json_path = dir + "/" + lod::kJsonName;
  if (::stat(json_path.c_str(), &st) != 0)
    throw file_error(dir, "not a LOD folder (no lod.json; build one with `ffvo map lod`)");
  const std::string json = read_small_file(json_path, "cannot read");
  const std::string hier_path = dir + "/" + lod::kHierarchyName;
  // lod.json names the format first, so a foreign folder reads "not a LOD folder" before any
  // complaint about binary details.
  const Json desc = lod::parse_json(json, json_path);
  const std::string hier = read_small_file(hier_path, "missing (not a complete LOD folder)");
  lod::decode_hierarchy(reinterpret_cast<const uint8_t*>(hier.data()), hier.size(), hier_path, info_, nodes_);
  lod::check_hierarchy(info_, nodes_, hier_path);
  lod::check_json_figures(desc, json_path, info_, nodes_.size());

  const std::string pts_path = dir + "/" + lod::kPointsName;
  fd_ = ::open(pts_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw file_error(pts_path, std::string("cannot open: ") + std::strerror(errno));
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw file_error(pts_path, "not a regular file");
  }
  const uint64_t want = info_.points * sizeof(LodPoint);
  if (uint64_t(st.st_size) != want) {
    ::close(fd_);
    fd_ = -1;
    throw file_error(pts_path, std::string(uint64_t(st.st_size) < want ? "too short" : "too long") +
                                   ": " + std::to_string(st.st_size) + " bytes, the hierarchy holds " +
                                   std::to_string(info_.points) + " points (" + std::to_string(want) +
                                   " bytes)");
  }
}

LodOctree::~LodOctree() {
  if (fd_ >= 0) ::close(fd_);
}

void LodOctree::read_node(size_t i, std::vector<LodPoint>& out) const {
  const std::string pts_path = dir_ + "/" + lod::kPointsName;
  if (i >= nodes_.size())
    throw file_error(dir_, "node " + std::to_string(i) + " of " + std::to_string(nodes_.size()) +
                               " requested");
  const LodNode& n = nodes_[i];
  const size_t at = out.size();
  out.resize(at + n.count);
  char* dst = reinterpret_cast<char*>(out.data() + at);
  const size_t bytes = size_t(n.count) * sizeof(LodPoint);
  off_t off = off_t(n.offset * sizeof(LodPoint));
  size_t done = 0;
  while (done < bytes) {
    ssize_t r = ::pread(fd_, dst + done, bytes - done, off + off_t(done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      const int e = errno;
      out.resize(at);
      throw file_error(pts_path, "node " + std::to_string(i) + ": " +
                                     (r == 0 ? std::string("file ends early (changed since opened?)")
                                             : std::string("read failed: ") + std::strerror(e)));
    }
    done += size_t(r);
  }
  if (lod::checksum(dst, bytes) != n.checksum) {
    out.resize(at);
    throw file_error(pts_path, "node " + std::to_string(i) + " (level " + std::to_string(n.level) +
                                   "): checksum mismatch (damaged file)");
  }
}

}  // namespace ffvo::map
