// Open3D's tensor point cloud carries arbitrary per-point attributes, so confidence and frame
// travel in the same binary PLY as the colours. Open3D picks the format from the extension and
// writes to a path it is given, so the temporary name keeps the extension.
#include "ffvo/map/cloud_io.h"

#include <open3d/geometry/PointCloud.h>
#include <open3d/t/geometry/PointCloud.h>
#include <open3d/t/io/PointCloudIO.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "ffvo/runtime/error.h"

namespace ffvo::map {

namespace {

namespace core = open3d::core;

std::string extension_of(const std::string& path) {
  const size_t dot = path.rfind('.');
  const size_t slash = path.rfind('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string checked_extension(const std::string& path) {
  const std::string e = extension_of(path);
  if (e != "ply" && e != "pcd")
    throw file_error(path, "unknown point-cloud format '." + e + "' (use .ply or .pcd)");
  return e;
}

// The vertex count a PLY header declares, or -1 when the header cannot be read; Open3D reports
// an empty PLY only as a failed read, which would hide the real problem.
long ply_vertex_count(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return -1;
  char line[256];
  long n = -1;
  for (int k = 0; k < 64 && std::fgets(line, sizeof line, f); ++k) {
    if (std::sscanf(line, "element vertex %ld", &n) == 1) break;
    if (std::strncmp(line, "end_header", 10) == 0) break;
  }
  std::fclose(f);
  return n;
}

// Open3D (rply) reports a failed write only on stderr - once per value - and still returns
// true, so a full disk or a file-size limit used to leave a truncated map.ply in place and exit
// 0. Hence a check for room before writing (a clear message instead of that flood) and a check
// of the written file after (room can run out while writing).
std::string mib(double bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f MiB", bytes / (1 << 20));
  return b;
}

void check_room(const std::string& path, uint64_t need) {
  std::string dir = path.rfind('/') == std::string::npos ? "." : path.substr(0, path.rfind('/') + 1);
  struct statvfs fs;
  if (::statvfs(dir.c_str(), &fs) == 0 && uint64_t(fs.f_bavail) * fs.f_frsize < need)
    throw file_error(path, "not enough space to write the point cloud: needs about " + mib(double(need)) +
                               ", " + mib(double(fs.f_bavail) * fs.f_frsize) + " free");
  struct rlimit rl;
  if (::getrlimit(RLIMIT_FSIZE, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY && need > rl.rlim_cur)
    throw file_error(path, "the point cloud (about " + mib(double(need)) + ") is larger than the file-size limit (" +
                               mib(double(rl.rlim_cur)) + ", ulimit -f)");
}

// The size a binary PLY must have: its header, then `element vertex` records of the declared
// properties. -1 when the header is not a binary PLY this checks (the caller then relies on
// the lower bound).
int64_t expected_ply_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  int64_t n = -1, record = 0;
  bool binary = false;
  static const std::pair<const char*, int> kTypes[] = {
      {"char", 1}, {"uchar", 1}, {"int8", 1}, {"uint8", 1}, {"short", 2}, {"ushort", 2}, {"int16", 2},
      {"uint16", 2}, {"int", 4}, {"uint", 4}, {"int32", 4}, {"uint32", 4}, {"float", 4}, {"float32", 4},
      {"double", 8}, {"float64", 8}};
  bool in_vertex = false;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string word;
    ss >> word;
    if (word == "format") {
      ss >> word;
      binary = word.rfind("binary", 0) == 0;
    } else if (word == "element") {
      std::string name;
      int64_t count = -1;
      ss >> name >> count;
      in_vertex = name == "vertex";
      if (in_vertex) n = count;
      else if (count != 0) return -1;  // another element with data: not a layout this checks
    } else if (word == "property" && in_vertex) {
      std::string type;
      ss >> type;
      int size = 0;
      for (const auto& t : kTypes) if (type == t.first) size = t.second;
      if (size == 0) return -1;  // a list property: variable length
      record += size;
    } else if (word == "end_header") {
      if (!binary || n < 0) return -1;
      return int64_t(in.tellg()) + n * record;
    }
  }
  return -1;
}

void check_written(const std::string& path, const std::string& tmp, const std::string& ext,
                   int64_t n) {
  int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  int e = fd < 0 ? errno : (::fsync(fd) == 0 ? 0 : errno);  // deferred write errors surface here
  if (fd >= 0) ::close(fd);
  struct stat st;
  if (!e && ::stat(tmp.c_str(), &st) != 0) e = errno;
  if (e) throw file_error(path, std::string("cannot finish writing the point cloud: ") + std::strerror(e));
  int64_t want = ext == "ply" ? expected_ply_size(tmp) : -1;
  bool short_file = want >= 0 ? int64_t(st.st_size) != want : int64_t(st.st_size) < n * 12;
  if (short_file)
    throw file_error(path, "the point cloud was not written completely (" + std::to_string(st.st_size) +
                               " bytes" + (want >= 0 ? " of " + std::to_string(want) : std::string()) +
                               "): disk full or a file-size limit?");
}

}  // namespace

void write_cloud(const std::string& path, const Cloud& c) {
  const std::string ext = checked_extension(path);
  check_cloud(c, path);
  const int64_t n = int64_t(c.size());
  open3d::t::geometry::PointCloud pc(
      core::Tensor(reinterpret_cast<const float*>(c.positions.data()), {n, 3}, core::Float32));
  if (!c.colors.empty())
    pc.SetPointColors(
        core::Tensor(reinterpret_cast<const uint8_t*>(c.colors.data()), {n, 3}, core::UInt8));
  if (!c.confidence.empty())
    pc.SetPointAttr("confidence", core::Tensor(c.confidence.data(), {n, 1}, core::Float32));
  if (!c.frame.empty())
    pc.SetPointAttr("frame", core::Tensor(c.frame.data(), {n, 1}, core::Int32));
  open3d::io::WritePointCloudOption opt;
  opt.write_ascii = open3d::io::WritePointCloudOption::IsAscii::Binary;
  const std::string tmp = path + ".tmp." + std::to_string(getpid()) + "." + ext;
  const uint64_t point_bytes = 12 + (c.colors.empty() ? 0 : 3) + (c.confidence.empty() ? 0 : 4) +
                               (c.frame.empty() ? 0 : 4);
  check_room(path, uint64_t(n) * point_bytes + 4096);
  if (!open3d::t::io::WritePointCloud(tmp, pc, opt)) {
    std::remove(tmp.c_str());
    throw file_error(path, "Open3D could not write the point cloud");
  }
  try {
    check_written(path, tmp, ext, n);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw file_error(path, "cannot rename the temporary file into place: " + why);
  }
}

Cloud read_cloud(const std::string& path) {
  const std::string ext = checked_extension(path);
  if (access(path.c_str(), R_OK) != 0) throw file_error(path, std::strerror(errno));
  if (ext == "ply" && ply_vertex_count(path) == 0) throw file_error(path, "the cloud has no points");
  open3d::t::geometry::PointCloud pc;
  if (!open3d::t::io::ReadPointCloud(path, pc, {}) || !pc.HasPointPositions())
    throw file_error(path, "Open3D could not read a point cloud from it");
  const core::Tensor pos = pc.GetPointPositions().To(core::Float32).Contiguous();
  const int64_t n = pos.GetLength();
  if (n == 0) throw file_error(path, "the cloud has no points");
  Cloud c;
  c.positions.resize(size_t(n));
  std::memcpy(c.positions.data(), pos.GetDataPtr(), size_t(n) * 3 * sizeof(float));
  if (pc.HasPointColors()) {
    core::Tensor col = pc.GetPointColors();
    // PCD colours come back as floats in [0, 1]; PLY colours as bytes.
    if (col.GetDtype() != core::UInt8)
      col = (col.To(core::Float32) * 255.0f + 0.5f).Clip(0, 255).To(core::UInt8);
    col = col.Contiguous();
    c.colors.resize(size_t(n));
    std::memcpy(c.colors.data(), col.GetDataPtr(), size_t(n) * 3);
  }
  if (pc.HasPointAttr("confidence")) {
    const core::Tensor t = pc.GetPointAttr("confidence").To(core::Float32).Contiguous();
    c.confidence.assign(t.GetDataPtr<float>(), t.GetDataPtr<float>() + n);
  }
  if (pc.HasPointAttr("frame")) {
    const core::Tensor t = pc.GetPointAttr("frame").To(core::Int32).Contiguous();
    c.frame.assign(t.GetDataPtr<int32_t>(), t.GetDataPtr<int32_t>() + n);
  }
  check_cloud(c, path);
  return c;
}

Cloud remove_statistical_outliers(const Cloud& c, int nb_neighbors, double std_ratio) {
  if (nb_neighbors < 1 || !(std_ratio > 0))
    throw Error("statistical outlier removal: need nb_neighbors >= 1 and std_ratio > 0");
  check_cloud(c, "statistical outlier removal");
  open3d::geometry::PointCloud legacy;
  legacy.points_.reserve(c.size());
  for (const Eigen::Vector3f& p : c.positions) legacy.points_.push_back(p.cast<double>());
  const auto result = legacy.RemoveStatisticalOutliers(size_t(nb_neighbors), std_ratio);
  const std::vector<size_t>& kept = std::get<1>(result);
  Cloud out;
  out.reserve(kept.size());
  for (size_t i : kept) {
    out.positions.push_back(c.positions[i]);
    if (!c.colors.empty()) out.colors.push_back(c.colors[i]);
    if (!c.confidence.empty()) out.confidence.push_back(c.confidence[i]);
    if (!c.frame.empty()) out.frame.push_back(c.frame[i]);
  }
  return out;
}

}  // namespace ffvo::map
