// Trajectory readers/writers. Each reader parses line by line so that every error can name the
// file and the 1-based line; nothing is skipped except blank and '#' comment lines.
#include "ffvo/postopt/trajectory_io.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// One data line split into fields: on whitespace, or (EuRoC) on commas with the fields trimmed,
// so that ",," yields an empty field that the caller reports instead of skipping.
std::vector<std::string> split_fields(const std::string& line, bool commas) {
  std::vector<std::string> out;
  if (commas) {
    size_t b = 0;
    while (true) {
      size_t e = line.find(',', b);
      std::string f = line.substr(b, e == std::string::npos ? std::string::npos : e - b);
      size_t l = f.find_first_not_of(" \t"), r = f.find_last_not_of(" \t");
      out.push_back(l == std::string::npos ? std::string() : f.substr(l, r - l + 1));
      if (e == std::string::npos) break;
      b = e + 1;
    }
    return out;
  }
  std::string cur;
  for (char c : line) {
    if (!std::isspace(static_cast<unsigned char>(c))) {
      cur += c;
    } else if (!cur.empty()) {
      out.push_back(cur);
      cur.clear();
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

struct LineReader {
  std::string path;
  std::ifstream in;
  int line_no = 0;

  explicit LineReader(const std::string& p) : path(p), in(p) {
    if (!in) throw file_error(path, "cannot open trajectory file");
  }
  // Next data line (skipping blank and comment lines); false at end of file.
  bool next(std::string* line) {
    while (std::getline(in, *line)) {
      ++line_no;
      if (!line->empty() && line->back() == '\r') line->pop_back();
      size_t p = line->find_first_not_of(" \t");
      if (p == std::string::npos || (*line)[p] == '#') continue;
      return true;
    }
    if (in.bad()) throw fail("read error");
    return false;
  }
  Error fail(const std::string& problem) const {
    return file_error(path + ":" + std::to_string(line_no), problem);
  }
  double number(const std::string& field, int index) const {
    if (field.empty()) throw fail("field " + std::to_string(index + 1) + " is empty");
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(field.c_str(), &end);
    if (end != field.c_str() + field.size())
      throw fail("field " + std::to_string(index + 1) + " is not a number: '" + field + "'");
    if (!std::isfinite(v))
      throw fail("field " + std::to_string(index + 1) + " is not finite: '" + field + "'");
    return v;
  }
  std::vector<double> numbers(const std::vector<std::string>& f, size_t n) const {
    std::vector<double> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = number(f[i], int(i));
    return v;
  }
};

Eigen::Quaterniond unit_quaternion(const LineReader& r, double w, double x, double y, double z) {
  Eigen::Quaterniond q(w, x, y, z);
  // stableNorm: a plain norm overflows to inf for components near 1e155 and more, and dividing
  // by inf would give a zero quaternion, read silently as the identity rotation.
  double n = q.coeffs().stableNorm();
  if (!(n > 1e-9)) throw r.fail("quaternion has zero length");
  q.coeffs() /= n;
  return q;
}

void check_increasing(const LineReader& r, const Trajectory& t) {
  size_t n = t.timestamps.size();
  // Equal stamps occur in real ground truth (TUM fr2/desk, EuRoC V102) and evo accepts them;
  // a stamp going backwards is a damaged file.
  if (n >= 2 && t.timestamps[n - 1] < t.timestamps[n - 2])
    throw r.fail("timestamp " + std::to_string(t.timestamps[n - 1]) +
                 " is before the previous one");
}

void check_not_empty(const LineReader& r, const Trajectory& t) {
  if (t.poses.empty()) throw file_error(r.path, "no poses in trajectory file");
}

// Sized to the result: "%.9f" of a large timestamp has hundreds of digits, and a fixed buffer
// would truncate it into a different, wrong number.
std::string fmt(const char* f, double v) {
  int n = std::snprintf(nullptr, 0, f, v);
  std::string s(size_t(n > 0 ? n : 0), '\0');
  std::snprintf(&s[0], s.size() + 1, f, v);
  return s;
}

}  // namespace

TrajectoryFormat parse_trajectory_format(const std::string& name) {
  std::string n = lower(name);
  if (n == "kitti") return TrajectoryFormat::kKitti;
  if (n == "tum") return TrajectoryFormat::kTum;
  if (n == "euroc") return TrajectoryFormat::kEuroc;
  throw Error("unknown trajectory format '" + name + "' (expected kitti, tum or euroc)");
}

const char* trajectory_format_name(TrajectoryFormat f) {
  switch (f) {
    case TrajectoryFormat::kKitti: return "kitti";
    case TrajectoryFormat::kTum: return "tum";
    case TrajectoryFormat::kEuroc: return "euroc";
  }
  return "?";
}

TrajectoryFormat guess_trajectory_format(const std::string& path) {
  std::string l = lower(path);
  if (ends_with(l, ".csv")) return TrajectoryFormat::kEuroc;
  if (ends_with(l, ".tum")) return TrajectoryFormat::kTum;
  LineReader r(path);
  std::string line;
  if (!r.next(&line)) throw file_error(path, "no poses in trajectory file");
  size_t n = split_fields(line, false).size();
  if (n == 12) return TrajectoryFormat::kKitti;
  if (n == 8) return TrajectoryFormat::kTum;
  throw r.fail("cannot tell the trajectory format from " + std::to_string(n) +
               " fields (KITTI has 12, TUM 8); name it with --format");
}

Trajectory read_kitti(const std::string& path) {
  LineReader r(path);
  Trajectory t;
  std::string line;
  while (r.next(&line)) {
    auto f = split_fields(line, false);
    if (f.size() != 12)
      throw r.fail("expected 12 numbers (KITTI 3x4 pose), found " + std::to_string(f.size()));
    auto v = r.numbers(f, 12);
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) p.matrix()(i, j) = v[size_t(i * 4 + j)];
    t.poses.push_back(p);
  }
  check_not_empty(r, t);
  return t;
}

Trajectory read_tum(const std::string& path) {
  LineReader r(path);
  Trajectory t;
  std::string line;
  while (r.next(&line)) {
    auto f = split_fields(line, false);
    if (f.size() != 8)
      throw r.fail("expected 8 numbers (TUM: timestamp tx ty tz qx qy qz qw), found " +
                   std::to_string(f.size()));
    auto v = r.numbers(f, 8);
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = unit_quaternion(r, v[7], v[4], v[5], v[6]).toRotationMatrix();
    p.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    t.poses.push_back(p);
    t.timestamps.push_back(v[0]);
    check_increasing(r, t);
  }
  check_not_empty(r, t);
  return t;
}

Trajectory read_euroc(const std::string& path) {
  LineReader r(path);
  Trajectory t;
  std::string line;
  while (r.next(&line)) {
    auto f = split_fields(line, true);
    if (f.size() < 8)
      throw r.fail("expected at least 8 comma-separated numbers (EuRoC: timestamp_ns, p xyz, "
                   "q wxyz), found " + std::to_string(f.size()));
    auto v = r.numbers(f, f.size());  // every column must be a finite number, not only the pose
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = unit_quaternion(r, v[4], v[5], v[6], v[7]).toRotationMatrix();
    p.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    t.poses.push_back(p);
    t.timestamps.push_back(v[0] / 1e9);  // nanoseconds -> seconds, as evo does
    check_increasing(r, t);
  }
  check_not_empty(r, t);
  return t;
}

Trajectory read_trajectory(const std::string& path, TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kKitti: return read_kitti(path);
    case TrajectoryFormat::kTum: return read_tum(path);
    case TrajectoryFormat::kEuroc: return read_euroc(path);
  }
  throw Error("unknown trajectory format");
}

void check_trajectory(const Trajectory& t, const std::string& what) {
  if (!t.timestamps.empty() && t.timestamps.size() != t.poses.size())
    throw Error(what + ": " + std::to_string(t.timestamps.size()) + " timestamps for " +
                std::to_string(t.poses.size()) + " poses");
  for (size_t i = 0; i < t.poses.size(); ++i) {
    if (!t.poses[i].matrix().allFinite())
      throw Error(what + ": pose " + std::to_string(i) + " has a non-finite entry");
    if (!t.timestamps.empty()) {
      if (!std::isfinite(t.timestamps[i]))
        throw Error(what + ": timestamp " + std::to_string(i) + " is not finite");
      if (i > 0 && t.timestamps[i] < t.timestamps[i - 1])
        throw Error(what + ": timestamp " + std::to_string(i) + " is before the previous one");
    }
  }
}

void write_kitti(const std::string& path, const Trajectory& t) {
  check_trajectory(t, path);
  std::string s;
  for (const auto& p : t.poses) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) {
        s += fmt("%.17g", p.matrix()(i, j));
        s += (i == 2 && j == 3) ? '\n' : ' ';
      }
  }
  write_file_atomic(path, s);
}

void write_tum(const std::string& path, const Trajectory& t) {
  check_trajectory(t, path);
  if (!t.has_timestamps()) throw file_error(path, "TUM output needs timestamps");
  std::string s = "# timestamp tx ty tz qx qy qz qw\n";
  for (size_t i = 0; i < t.size(); ++i) {
    Eigen::Quaterniond q(t.poses[i].rotation());
    const Eigen::Vector3d& x = t.poses[i].translation();
    s += fmt("%.9f", t.timestamps[i]);
    for (double v : {x.x(), x.y(), x.z(), q.x(), q.y(), q.z(), q.w()}) s += " " + fmt("%.17g", v);
    s += '\n';
  }
  write_file_atomic(path, s);
}

void write_euroc(const std::string& path, const Trajectory& t) {
  check_trajectory(t, path);
  if (!t.has_timestamps()) throw file_error(path, "EuRoC output needs timestamps");
  std::string s = "#timestamp [ns], p_x [m], p_y [m], p_z [m], q_w [], q_x [], q_y [], q_z []\n";
  for (size_t i = 0; i < t.size(); ++i) {
    Eigen::Quaterniond q(t.poses[i].rotation());
    const Eigen::Vector3d& x = t.poses[i].translation();
    double ns = std::round(t.timestamps[i] * 1e9);
    if (!std::isfinite(ns))
      throw file_error(path, "timestamp " + fmt("%g", t.timestamps[i]) + " s is too large for EuRoC nanoseconds");
    s += fmt("%.0f", ns);
    for (double v : {x.x(), x.y(), x.z(), q.w(), q.x(), q.y(), q.z()}) s += "," + fmt("%.17g", v);
    s += '\n';
  }
  write_file_atomic(path, s);
}

void write_trajectory(const std::string& path, const Trajectory& t, TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kKitti: return write_kitti(path, t);
    case TrajectoryFormat::kTum: return write_tum(path, t);
    case TrajectoryFormat::kEuroc: return write_euroc(path, t);
  }
}

}  // namespace ffvo::postopt
