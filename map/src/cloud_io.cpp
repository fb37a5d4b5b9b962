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

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>
#include <vector>

#include "ffvo/runtime/error.h"
#include "ply_types.h"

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
      PlyType t;
      if (!parse_ply_type(type, &t)) return -1;  // a list property: variable length
      record += t.bytes;
    } else if (word == "end_header") {
      if (!binary || n < 0) return -1;
      const int64_t header = int64_t(in.tellg());
      if (header < 0) return -1;  // the stream failed (end_header without a newline)
      // A declared count no file can hold (1e18 x 22 bytes overflowed int64 here; fuzz_cloud).
      if (record > 0 && n > (std::numeric_limits<int64_t>::max() - header) / record)
        return std::numeric_limits<int64_t>::max();
      return header + n * record;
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

// Open3D names a point cloud's attribute tensors after the file's fields, and builds "positions"
// from x y z, "colors" from red green blue / rgb and "normals" from nx ny nz / normal_*: a field
// that is itself called one of those collides with the tensor being filled, and its ASCII PCD
// reader then writes past the heap block (fuzz_cloud: glibc's "unaligned tcache chunk", ASan
// CHECK failures in its quarantine; a "positions" field of N x 1 read as N x 3).
bool open3d_reserved_name(const std::string& name) {
  return name == "positions" || name == "colors" || name == "normals";
}

// Open3D 0.16's PLY reader (rply) dereferences a null name for a "property" line without a type
// and a name: `ffvo render --cloud` died with SIGSEGV (found by fuzz/fuzz_cloud). So every
// property line must be "property TYPE NAME" or "property list TYPE TYPE NAME" with known types,
// and the header's other lines than comments printable ASCII. The vertex element must have x, y
// and z, and red, green and blue all or none: Open3D fills a missing one with uninitialised
// memory instead of refusing the file (valgrind on fuzz_cloud's corpus), i.e. silently wrong
// points. No property name twice in an element, no element twice (which one would Open3D read?).
void check_ply_header(const std::string& path) {
  auto known = [](const std::string& name) {
    PlyType t;
    return parse_ply_type(name, &t);
  };
  std::ifstream in(path, std::ios::binary);
  std::string line;
  bool in_vertex = false;
  std::vector<std::string> vertex_props, element_props, elements;
  auto check_vertex = [&] {
    auto has = [&](const char* n) { return std::find(vertex_props.begin(), vertex_props.end(), n) != vertex_props.end(); };
    for (const char* n : {"x", "y", "z"})
      if (!has(n)) throw file_error(path, std::string("PLY header: the vertex element has no property '") + n + "'");
    const int colours = has("red") + has("green") + has("blue");
    if (colours != 0 && colours != 3)
      throw file_error(path, "PLY header: the vertex element has some of red, green, blue but not all three");
  };
  for (int k = 1; k <= 1024 && std::getline(in, line); ++k) {
    // rply reads header words with signed chars: a byte above 127 in a name gave a negative
    // memmove size and SIGSEGV (fuzz_cloud, 5th run). A PLY header is ASCII.
    const bool remark = line.rfind("comment", 0) == 0 || line.rfind("obj_info", 0) == 0;
    for (unsigned char ch : line)
      if (!remark && ((ch < 0x20 && ch != '\t' && ch != '\r') || ch > 0x7e))
        throw file_error(path, "PLY header line " + std::to_string(k) + " is not printable ASCII");
    std::istringstream ss(line);
    std::vector<std::string> w;
    for (std::string t; ss >> t;) w.push_back(t);
    if (w.empty() || w[0] != "property") {
      if (!w.empty() && w[0] == "element") {
        const std::string name = w.size() >= 2 ? w[1] : "";
        if (std::find(elements.begin(), elements.end(), name) != elements.end())
          throw file_error(path, "PLY header line " + std::to_string(k) + ": element '" + name + "' appears twice");
        elements.push_back(name);
        in_vertex = name == "vertex";
        element_props.clear();
      }
      if (!w.empty() && w[0] == "end_header") {
        check_vertex();
        return;
      }
      continue;
    }
    const bool ok = w.size() >= 2 && w[1] == "list"
                        ? w.size() == 5 && known(w[2]) && known(w[3])
                        : w.size() == 3 && known(w[1]);
    if (!ok) throw file_error(path, "PLY header line " + std::to_string(k) + ": '" + line +
                                        "' is not 'property TYPE NAME' with a known type");
    const std::string& name = w.back();
    if (in_vertex && open3d_reserved_name(name))
      throw file_error(path, "PLY header line " + std::to_string(k) + ": a vertex property may not be called '" + name +
                                 "' (Open3D's own attribute name)");
    if (std::find(element_props.begin(), element_props.end(), name) != element_props.end())
      throw file_error(path, "PLY header line " + std::to_string(k) + ": property '" + name + "' appears twice");
    element_props.push_back(name);
    if (in_vertex) vertex_props.push_back(name);
  }
}

// What a PCD header must say before Open3D sees the file. Open3D 0.16's PCD reader leaves the
// point count uninitialised when WIDTH / HEIGHT / POINTS are missing, and trusts any declared
// count: a 300-byte file became a cloud of millions of zero points under ASan's malloc fill
// (found by fuzz/fuzz_cloud). So: the standard lines are required, agree with each other, and
// the declared points fit in the file (ASCII: at least one byte per value; binary: the record
// size; binary_compressed: LZF expands at most 88x, 264 bytes from 3).
void check_pcd_header(const std::string& path, uint64_t file_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string line, data;
  std::vector<int64_t> sizes, counts;
  size_t n_fields = 0, n_types = 0;
  int64_t width = -1, height = -1, points = -1;
  auto fail = [&](const std::string& m) { return file_error(path, "PCD header: " + m); };
  auto ints = [&](std::istringstream& ss, const char* key) {
    std::vector<int64_t> v;
    std::string w;
    while (ss >> w) {
      char* end = nullptr;
      long long x = std::strtoll(w.c_str(), &end, 10);
      if (end == w.c_str() || *end || x < 0) throw fail(std::string(key) + " '" + w + "' is not a count");
      v.push_back(x);
    }
    return v;
  };
  // Open3D takes the last of a repeated header line, this check would count them all: a key
  // twice is an error. FIELDS must name x, y and z (else Open3D leaves them uninitialised).
  std::vector<std::string> keys, fields;
  for (int k = 0; k < 64 && data.empty() && std::getline(in, line); ++k) {
    std::istringstream ss(line);
    std::string key;
    if (!(ss >> key) || key[0] == '#') continue;
    for (unsigned char ch : line)  // as in a PLY header: field names reach Open3D's tensor names
      if ((ch < 0x20 && ch != '\t' && ch != '\r') || ch > 0x7e) throw fail(key + " line is not printable ASCII");
    if (std::find(keys.begin(), keys.end(), key) != keys.end()) throw fail(key + " appears twice");
    keys.push_back(key);
    if (key == "FIELDS") {
      for (std::string w; ss >> w; ++n_fields) {
        if (std::find(fields.begin(), fields.end(), w) != fields.end()) throw fail("field '" + w + "' appears twice");
        if (open3d_reserved_name(w)) throw fail("a field may not be called '" + w + "' (Open3D's own attribute name)");
        fields.push_back(w);
      }
    } else if (key == "TYPE") {
      for (std::string w; ss >> w;) ++n_types;
    } else if (key == "SIZE") {
      sizes = ints(ss, "SIZE");
    } else if (key == "COUNT") {
      counts = ints(ss, "COUNT");
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      auto v = ints(ss, key.c_str());
      if (v.size() != 1) throw fail(key + " needs one value");
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = v[0];
    } else if (key == "DATA") {
      ss >> data;
    }
  }
  if (data.empty()) throw fail("no DATA line");
  if (data != "ascii" && data != "binary" && data != "binary_compressed")
    throw fail("DATA '" + data + "' is not ascii, binary or binary_compressed");
  for (const char* axis : {"x", "y", "z"})
    if (std::find(fields.begin(), fields.end(), axis) == fields.end())
      throw fail(std::string("FIELDS has no '") + axis + "'");
  if (n_fields == 0 || sizes.size() != n_fields || n_types != n_fields ||
      (!counts.empty() && counts.size() != n_fields))
    throw fail("FIELDS, SIZE, TYPE and COUNT must list the same number of fields");
  if (width < 0 || height < 0 || points < 0) throw fail("WIDTH, HEIGHT and POINTS are required");
  if (height != 0 && width > points / height) throw fail("WIDTH x HEIGHT differs from POINTS");
  if (width * height != points) throw fail("WIDTH x HEIGHT differs from POINTS");
  uint64_t values = 0, record = 0;
  for (size_t i = 0; i < n_fields; ++i) {
    const int64_t c = counts.empty() ? 1 : counts[i];
    if (sizes[i] > 8 || c > (1 << 20)) throw fail("a field's SIZE or COUNT is out of range");
    values += uint64_t(c);
    record += uint64_t(c) * uint64_t(sizes[i]);
  }
  const std::streamoff at = in.tellg();
  const uint64_t rest = at < 0 ? 0 : file_bytes - std::min<uint64_t>(file_bytes, uint64_t(at));
  const uint64_t room = data == "ascii" ? rest / std::max<uint64_t>(values, 1)
                      : data == "binary_compressed" ? 88 * rest / std::max<uint64_t>(record, 1)
                                                    : rest / std::max<uint64_t>(record, 1);
  if (uint64_t(points) > room)
    throw fail("declares " + std::to_string(points) + " points, more than its " + std::to_string(rest) +
               " bytes of " + data + " data can hold");
  // Open3D leaves the values of ASCII lines it cannot parse, and of lines missing at the end,
  // uninitialised (valgrind over fuzz_cloud's corpus): each of the first POINTS data lines must
  // hold exactly the header's number of values, all numbers.
  if (data == "ascii") {
    std::string row;
    for (int64_t i = 0; i < points; ++i) {
      if (!std::getline(in, row))
        throw fail("declares " + std::to_string(points) + " points, the ASCII data has " + std::to_string(i));
      std::istringstream ss(row);
      uint64_t got = 0;
      for (std::string w; ss >> w; ++got) {
        char* end = nullptr;
        std::strtod(w.c_str(), &end);
        if (end == w.c_str() || *end)
          throw fail("ASCII data row " + std::to_string(i + 1) + ": '" + w + "' is not a number");
      }
      if (got != values)
        throw fail("ASCII data row " + std::to_string(i + 1) + " has " + std::to_string(got) + " values, not " +
                   std::to_string(values));
    }
  }
}

// Open3D reports some malformed files (an unknown PCD field type, a bad count) by throwing
// std::runtime_error with a coloured "[Open3D Error] (function) file.cpp:123: problem" text; that
// reached the CLI as "internal error" without the file's name (found by fuzz/fuzz_cloud). The
// problem is kept, the colour codes and source location are not.
std::string open3d_problem(const char* what) {
  std::string s;
  for (const char* p = what; *p; ++p) {
    if (*p == '\x1b') {  // ESC [ ... m
      while (*p && *p != 'm') ++p;
      if (!*p) break;
      continue;
    }
    s += *p;
  }
  const size_t at = s.find(".cpp:");
  if (at != std::string::npos) {
    const size_t colon = s.find(": ", at);
    if (colon != std::string::npos) s = s.substr(colon + 2);
  }
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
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
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw file_error(path, std::strerror(errno));
  if (ext == "pcd") check_pcd_header(path, uint64_t(st.st_size));
  if (ext == "ply") check_ply_header(path);
  // A binary PLY must hold the vertices its header declares (Open3D allocates them first); an
  // ASCII one needs at least a byte per vertex.
  const int64_t want = ext == "ply" ? expected_ply_size(path) : -1;
  if (want >= 0 && int64_t(st.st_size) < want)
    throw file_error(path, "truncated: the PLY header declares " + std::to_string(ply_vertex_count(path)) +
                               " points (" + std::to_string(want) + " bytes), the file has " +
                               std::to_string(st.st_size));
  if (ext == "ply" && ply_vertex_count(path) > int64_t(st.st_size))
    throw file_error(path, "the PLY header declares " + std::to_string(ply_vertex_count(path)) +
                               " points, more than its " + std::to_string(st.st_size) + " bytes can hold");
  open3d::t::geometry::PointCloud pc;
  bool read = false;
  try {
    read = open3d::t::io::ReadPointCloud(path, pc, {});
  } catch (const std::bad_alloc&) {
    throw file_error(path, "the point cloud it declares does not fit in memory");
  } catch (const std::exception& e) {
    throw file_error(path, "Open3D could not read a point cloud from it: " + open3d_problem(e.what()));
  }
  if (!read || !pc.HasPointPositions()) throw file_error(path, "Open3D could not read a point cloud from it");
  const core::Tensor pos = pc.GetPointPositions().To(core::Float32).Contiguous();
  const int64_t n = pos.GetLength();
  if (n == 0) throw file_error(path, "the cloud has no points");
  // Open3D names its attributes after the file's fields, so a PCD field called "positions" or
  // "colors" replaces the tensor it builds from x y z / rgb (fuzz_cloud: a 16 x 1 "positions",
  // read as 16 x 3, overran the heap). Every attribute must have the shape it is read with.
  auto check_shape = [&](const core::Tensor& t, const char* what, int64_t cols) {
    const core::SizeVector sh = t.GetShape();
    const bool ok = cols == 1 ? (sh.size() == 1 && sh[0] == n) || (sh.size() == 2 && sh[0] == n && sh[1] == 1)
                              : sh.size() == 2 && sh[0] == n && sh[1] == cols;
    if (!ok)
      throw file_error(path, std::string("the ") + what + " read as a tensor of shape " + sh.ToString() +
                                 ", not one row per point (a field named like one of Open3D's attributes?)");
  };
  check_shape(pos, "positions", 3);
  Cloud c;
  c.positions.resize(size_t(n));
  std::memcpy(c.positions.data(), pos.GetDataPtr(), size_t(n) * 3 * sizeof(float));
  if (pc.HasPointColors()) {
    core::Tensor col = pc.GetPointColors();
    // PCD colours come back as floats in [0, 1]; PLY colours as bytes.
    if (col.GetDtype() != core::UInt8)
      col = (col.To(core::Float32) * 255.0f + 0.5f).Clip(0, 255).To(core::UInt8);
    col = col.Contiguous();
    check_shape(col, "colours", 3);
    c.colors.resize(size_t(n));
    std::memcpy(c.colors.data(), col.GetDataPtr(), size_t(n) * 3);
  }
  if (pc.HasPointAttr("confidence")) {
    const core::Tensor t = pc.GetPointAttr("confidence").To(core::Float32).Contiguous();
    check_shape(t, "confidences", 1);
    c.confidence.assign(t.GetDataPtr<float>(), t.GetDataPtr<float>() + n);
  }
  if (pc.HasPointAttr("frame")) {
    const core::Tensor t = pc.GetPointAttr("frame").To(core::Int32).Contiguous();
    check_shape(t, "frames", 1);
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
