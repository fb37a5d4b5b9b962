// LodBuilder: validates and spills the incoming points, then (finish) builds the tree
// (lod_tree_build.cpp) into a work folder next to the output and installs it with one rename.
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "ffvo/map/lod_octree.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "lod_format.h"
#include "lod_temp_file.h"
#include "lod_tree_build.h"

namespace ffvo::map {

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string parent_of(const std::string& path) {
  const size_t s = path.find_last_of('/');
  if (s == std::string::npos) return ".";
  return s == 0 ? "/" : path.substr(0, s);
}

bool exists(const std::string& path, bool* is_dir = nullptr) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return false;
  if (is_dir) *is_dir = S_ISDIR(st.st_mode);
  return true;
}

// An existing output is replaced only when it is a LOD folder: anything else is the user's.
void check_replaceable(const std::string& out_dir) {
  bool is_dir = false;
  if (!exists(out_dir, &is_dir)) return;
  if (!is_dir || !lod::looks_like_lod_folder(out_dir))
    throw file_error(out_dir, "exists and is not a LOD folder; not replacing it (choose another output)");
}

uint64_t file_bytes(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? uint64_t(st.st_size) : 0;
}

void sync_dir(const std::string& dir) {
  int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// Work folders ("<name>.lodtmp.<pid>.<n>") that a builder killed mid-build (SIGKILL, power loss)
// left next to the output: removed when their process is gone.
void remove_stale_work_dirs(const std::string& out_dir) {
  const size_t slash = out_dir.find_last_of('/');
  const std::string parent = parent_of(out_dir);
  const std::string prefix = out_dir.substr(slash == std::string::npos ? 0 : slash + 1) + ".lodtmp.";
  DIR* d = ::opendir(parent.c_str());
  if (!d) return;
  std::vector<std::string> stale;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos || rest.find_first_not_of("0123456789") != dot) continue;
    const long pid = std::atol(rest.substr(0, dot).c_str());
    if (pid > 0 && pid != long(::getpid()) && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH)
      stale.push_back(parent + "/" + name);
  }
  ::closedir(d);
  for (const std::string& s : stale) lod::remove_flat_dir(s);
}

std::atomic<uint64_t> g_builder_serial{0};

}  // namespace

struct LodBuilder::Impl {
  std::string out_dir, work_dir, spill_dir;
  LodBuildOptions opt;
  bool has_colour = true, has_confidence = true;
  std::unique_ptr<lod::PointFile> spill;
  uint64_t total = 0;
  std::array<float, 3> lo{}, hi{};
  double ingest_s = 0;
  bool done = false;  // finish() ran (successfully or not): no more points

  ~Impl() {
    spill.reset();
    if (!spill_dir.empty() && spill_dir != work_dir) lod::remove_flat_dir(spill_dir);
    if (!work_dir.empty()) lod::remove_flat_dir(work_dir);
  }
};

LodBuilder::LodBuilder(const std::string& out_dir_in, const LodBuildOptions& opt) : impl_(new Impl) {
  std::string out_dir = out_dir_in;
  while (out_dir.size() > 1 && out_dir.back() == '/') out_dir.pop_back();
  if (out_dir.empty()) throw Error("LOD build: empty output folder name");
  if (opt.grid < 1 || opt.grid > 4096) throw Error("LOD build: grid must be in 1..4096, got " + std::to_string(opt.grid));
  if (opt.leaf_points < 1) throw Error("LOD build: leaf_points must be at least 1");
  if (opt.max_level > lod::kMaxLevel)
    throw Error("LOD build: max_level must be at most " + std::to_string(lod::kMaxLevel));
  if (opt.memory_points < opt.leaf_points)
    throw Error("LOD build: memory_points (" + std::to_string(opt.memory_points) +
                ") must be at least leaf_points (" + std::to_string(opt.leaf_points) + ")");
  check_replaceable(out_dir);  // fail before any work, and again before replacing
  Impl& m = *impl_;
  m.out_dir = out_dir;
  m.opt = opt;
  const std::string tag = ".lodtmp." + std::to_string(::getpid()) + "." + std::to_string(g_builder_serial++);
  make_dirs(parent_of(out_dir));
  remove_stale_work_dirs(out_dir);
  m.work_dir = out_dir + tag;
  if (::mkdir(m.work_dir.c_str(), 0755) != 0)
    throw file_error(m.work_dir, std::string("cannot create the build folder: ") + std::strerror(errno));
  if (opt.temp_dir.empty()) {
    m.spill_dir = m.work_dir;
  } else {
    make_dirs(opt.temp_dir);
    m.spill_dir = opt.temp_dir + "/ffvo_lod_spill" + tag;
    if (::mkdir(m.spill_dir.c_str(), 0755) != 0) {
      const int e = errno;
      m.spill_dir.clear();
      throw file_error(opt.temp_dir + "/ffvo_lod_spill" + tag,
                       std::string("cannot create the spill folder: ") + std::strerror(e));
    }
  }
  m.spill = std::make_unique<lod::PointFile>(m.spill_dir + "/spill.bin",
                                             std::min<size_t>(opt.memory_points, size_t(1) << 20));
  m.lo.fill(std::numeric_limits<float>::infinity());
  m.hi.fill(-std::numeric_limits<float>::infinity());
}

LodBuilder::~LodBuilder() = default;

void LodBuilder::set_attributes(bool has_colour, bool has_confidence) {
  impl_->has_colour = has_colour;
  impl_->has_confidence = has_confidence;
}

void LodBuilder::add(const LodPoint* points, size_t n) {
  Impl& m = *impl_;
  if (m.done) throw Error(m.out_dir + ": LOD build: add() after finish()");
  const double t0 = now_s();
  // The whole batch is checked first, so a bad point leaves the builder as it was.
  for (size_t i = 0; i < n; ++i) {
    const LodPoint& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      char buf[200];
      std::snprintf(buf, sizeof buf, ": LOD build: point %llu is not finite (%g, %g, %g)",
                    (unsigned long long)(m.total + i), double(p.x), double(p.y), double(p.z));
      throw Error(m.out_dir + buf);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const float v[3] = {points[i].x, points[i].y, points[i].z};
    for (int a = 0; a < 3; ++a) {
      m.lo[a] = std::min(m.lo[a], v[a]);
      m.hi[a] = std::max(m.hi[a], v[a]);
    }
  }
  m.spill->append(points, n);
  m.total += n;
  m.ingest_s += now_s() - t0;
}

LodBuildStats LodBuilder::finish() {
  Impl& m = *impl_;
  if (m.done) throw Error(m.out_dir + ": LOD build: finish() called twice");
  m.done = true;
  const double t0 = now_s();
  if (m.total == 0) throw Error(m.out_dir + ": LOD build: no points");

  // Root cube: the bounds' largest edge, slightly enlarged so no point sits on the far faces,
  // and never zero (one point, or all points equal).
  LodInfo info;
  double extent = 0, far = 1;
  for (int a = 0; a < 3; ++a) {
    extent = std::max(extent, double(m.hi[a]) - double(m.lo[a]));
    far = std::max({far, std::fabs(double(m.lo[a])), std::fabs(double(m.hi[a]))});
  }
  info.size = extent * (1 + 1e-5) + 1e-6 * far;
  for (int a = 0; a < 3; ++a) info.origin[a] = 0.5 * (double(m.lo[a]) + double(m.hi[a])) - 0.5 * info.size;
  info.lo = m.lo;
  info.hi = m.hi;
  info.grid = m.opt.grid;
  info.points = m.total;
  info.has_colour = m.has_colour;
  info.has_confidence = m.has_confidence;

  lod::TreeParams tp;
  tp.origin = info.origin;
  tp.size = info.size;
  tp.grid = m.opt.grid;
  tp.leaf_points = m.opt.leaf_points;
  tp.max_level = m.opt.max_level;
  tp.memory_points = m.opt.memory_points;
  tp.temp_dir = m.spill_dir;
  const std::string points_path = m.work_dir + "/" + lod::kPointsName;
  lod::PointFile points(points_path, std::min<size_t>(m.opt.memory_points, size_t(1) << 20), true);
  lod::TreeBuilder tb(tp, points);
  tb.build(std::move(m.spill), m.total);
  points.sync();

  // Final order: breadth first, so every node's children are consecutive and after it.
  const std::vector<lod::BuildNode>& bn = tb.nodes();
  std::vector<int32_t> order;
  order.reserve(bn.size());
  order.push_back(0);
  for (size_t i = 0; i < order.size(); ++i)
    for (int32_t c : bn[size_t(order[i])].child)
      if (c >= 0) order.push_back(c);
  std::vector<LodNode> nodes(order.size());
  std::vector<uint32_t> index_of(bn.size(), 0);
  for (size_t i = 0; i < order.size(); ++i) index_of[size_t(order[i])] = uint32_t(i);
  uint32_t deepest = 0;
  for (size_t i = 0; i < order.size(); ++i) {
    const lod::BuildNode& b = bn[size_t(order[i])];
    LodNode& n = nodes[i];
    n.level = b.level;
    n.key = b.key;
    n.offset = b.offset;
    n.count = b.count;
    n.checksum = b.checksum;
    for (int oct = 0; oct < 8; ++oct) {
      if (b.child[oct] < 0) continue;
      if (!n.child_mask) n.first_child = index_of[size_t(b.child[oct])];
      n.child_mask |= uint8_t(1u << oct);
    }
    deepest = std::max<uint32_t>(deepest, b.level);
  }
  for (size_t i = nodes.size(); i-- > 0;) {
    LodNode& n = nodes[i];
    n.subtree_points = n.count;
    for (int k = 0; k < __builtin_popcount(n.child_mask); ++k)
      n.subtree_points += nodes[n.first_child + size_t(k)].subtree_points;
  }
  info.levels = deepest + 1;
  const std::string hier_path = m.work_dir + "/" + lod::kHierarchyName;
  const std::vector<uint8_t> hier = lod::encode_hierarchy(info, nodes);
  lod::check_hierarchy(info, nodes, hier_path);  // the builder's own invariant, cheap
  write_file_atomic(hier_path, hier.data(), hier.size());
  write_file_atomic(m.work_dir + "/" + lod::kJsonName, lod::encode_json(info, nodes));
  if (m.spill_dir != m.work_dir) {
    lod::remove_flat_dir(m.spill_dir);
    m.spill_dir.clear();
  }
  sync_dir(m.work_dir);

  LodBuildStats st;
  st.points = m.total;
  st.nodes = nodes.size();
  st.levels = info.levels;
  st.bytes = file_bytes(points_path) + file_bytes(hier_path) + file_bytes(m.work_dir + "/" + lod::kJsonName);
  st.peak_points_in_memory = tb.peak_points();
  st.ingest_s = m.ingest_s;

  // Install: a fresh name is one rename; an existing LOD folder is swapped atomically with the
  // new one (renameat2 RENAME_EXCHANGE), so a reader sees the old folder or the new, whole.
  check_replaceable(m.out_dir);
  bool is_dir = false;
  if (exists(m.out_dir, &is_dir)) {
    if (::renameat2(AT_FDCWD, m.work_dir.c_str(), AT_FDCWD, m.out_dir.c_str(), RENAME_EXCHANGE) != 0) {
      // Filesystems without the exchange: move the old one aside, then the new one in.
      const std::string old = m.work_dir + ".old";
      if (::rename(m.out_dir.c_str(), old.c_str()) != 0 || ::rename(m.work_dir.c_str(), m.out_dir.c_str()) != 0)
        throw file_error(m.out_dir, std::string("cannot replace: ") + std::strerror(errno));
      lod::remove_flat_dir(old);
      m.work_dir.clear();
    }
    // After the exchange work_dir holds the old folder; ~Impl removes it.
  } else {
    if (::rename(m.work_dir.c_str(), m.out_dir.c_str()) != 0)
      throw file_error(m.out_dir, std::string("cannot create: ") + std::strerror(errno));
    m.work_dir.clear();
  }
  sync_dir(parent_of(m.out_dir));
  if (!m.work_dir.empty()) {
    lod::remove_flat_dir(m.work_dir);
    m.work_dir.clear();
  }
  st.build_s = now_s() - t0;
  return st;
}

}  // namespace ffvo::map
