// The LOD octree (ffvo/map/lod_octree.h): every point stored exactly once, in its node's cube,
// at most one per lattice cell above the leaves; out-of-core builds (many pieces) as exact;
// byte-identical rebuilds; and each kind of damaged or foreign folder an error naming the file.
#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "ffvo/map/lod_octree.h"
#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"
#include "lod_test_files.h"

using namespace ffvo::map;
using lod_test::error_of;
using lod_test::read_file;
using lod_test::remove_tree;

namespace {

std::string temp_path(const std::string& name) { return lod_test::temp_path("test_lod_", name); }

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> out;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      std::string n = e->d_name;
      if (n != "." && n != "..") out.push_back(n);
    }
    closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void write_file(const std::string& path, const std::string& s) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << s;
}

enum class Shape { Cube, Plane, Line, Same };

std::vector<LodPoint> make_points(size_t n, Shape shape, uint32_t seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.0f, 80.0f);
  std::vector<LodPoint> v(n);
  for (size_t i = 0; i < n; ++i) {
    LodPoint& p = v[i];
    switch (shape) {
      case Shape::Cube: p.x = u(rng); p.y = u(rng); p.z = u(rng) * 0.2f; break;
      case Shape::Plane: p.x = u(rng); p.y = u(rng); p.z = 3.0f; break;
      case Shape::Line: p.x = u(rng); p.y = -2.0f; p.z = 1.5f; break;
      case Shape::Same: p.x = 1.25f; p.y = -7.5f; p.z = 1000.0f; break;
    }
    p.r = uint8_t(rng());
    p.g = uint8_t(rng());
    p.b = uint8_t(rng());
    p.confidence = uint8_t(i);  // distinguishes repeated positions
  }
  return v;
}

LodBuildStats build(const std::string& dir, const std::vector<LodPoint>& pts, LodBuildOptions opt,
                    size_t batch = 777) {
  LodBuilder b(dir, opt);
  for (size_t i = 0; i < pts.size(); i += batch) b.add(pts.data() + i, std::min(batch, pts.size() - i));
  return b.finish();
}

bool less_bytes(const LodPoint& a, const LodPoint& b) { return std::memcmp(&a, &b, sizeof a) < 0; }

// Everything the format promises, checked from the reader's side.
void verify(const std::string& dir, std::vector<LodPoint> input, uint32_t leaf_points) {
  LodOctree t(dir);
  const LodInfo& info = t.info();
  ASSERT_EQ(info.points, input.size());
  const std::vector<LodNode>& nodes = t.nodes();
  std::vector<LodPoint> all;
  uint32_t deepest = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const LodNode& n = nodes[i];
    std::vector<LodPoint> pts;
    t.read_node(i, pts);
    ASSERT_EQ(pts.size(), n.count);
    std::array<double, 3> lo, hi;
    lod_node_bounds(info, n, lo, hi);
    const double tol = 1e-9 * info.size;
    const double spacing = lod_node_spacing(info, n);
    std::set<uint64_t> cells;
    for (const LodPoint& p : pts) {
      const double v[3] = {p.x, p.y, p.z};
      uint64_t cell = 0;
      for (int a = 0; a < 3; ++a) {
        ASSERT_GE(v[a], lo[a] - tol) << "node " << i << " axis " << a;
        ASSERT_LE(v[a], hi[a] + tol) << "node " << i << " axis " << a;
        const double c = (v[a] - lo[a]) / spacing;
        cell = cell * info.grid + std::min<uint64_t>(c > 0 ? uint64_t(c) : 0, info.grid - 1);
      }
      if (n.child_mask) {
        EXPECT_TRUE(cells.insert(cell).second) << "node " << i << ": two points in one cell";
      }
    }
    if (!n.child_mask && n.level < 24) {
      EXPECT_LE(n.subtree_points, leaf_points) << "leaf " << i << " above the deepest level";
    }
    uint64_t sum = n.count;
    for (int k = 0; k < __builtin_popcount(n.child_mask); ++k) sum += nodes[n.first_child + k].subtree_points;
    EXPECT_EQ(sum, n.subtree_points) << "node " << i;
    deepest = std::max<uint32_t>(deepest, n.level);
    all.insert(all.end(), pts.begin(), pts.end());
  }
  EXPECT_EQ(info.levels, deepest + 1);
  ASSERT_EQ(all.size(), input.size());
  std::sort(all.begin(), all.end(), less_bytes);
  std::sort(input.begin(), input.end(), less_bytes);
  for (size_t i = 0; i < all.size(); ++i)
    ASSERT_EQ(std::memcmp(&all[i], &input[i], sizeof(LodPoint)), 0) << "point " << i << " differs";
}

LodBuildOptions small_opts() {
  LodBuildOptions o;
  o.grid = 8;
  o.leaf_points = 200;
  o.memory_points = 100000;
  return o;
}

}  // namespace

TEST(LodOctree, InMemoryBuildStoresEveryPointOnce) {
  const std::string dir = temp_path("cube");
  const auto pts = make_points(30000, Shape::Cube);
  const LodBuildStats st = build(dir, pts, small_opts());
  EXPECT_EQ(st.points, pts.size());
  EXPECT_GT(st.nodes, 8u);
  EXPECT_GT(st.levels, 2u);
  verify(dir, pts, 200);
  // The root holds a sample, not everything: at most grid^3 points.
  LodOctree t(dir);
  EXPECT_GT(t.nodes()[0].count, 0u);
  EXPECT_LE(t.nodes()[0].count, 8u * 8u * 8u);
  remove_tree(dir);
}

TEST(LodOctree, FineLatticeStillOnePointPerCell) {
  // grid 64: the big nodes mark cells in a bitmap, the small ones (fewer than 64^3 / 64 points)
  // in a hash set; both must keep one point per cell.
  const std::string dir = temp_path("fine");
  const auto pts = make_points(30000, Shape::Cube, 5);
  LodBuildOptions o = small_opts();
  o.grid = 64;
  o.leaf_points = 100;
  build(dir, pts, o);
  verify(dir, pts, 100);
  remove_tree(dir);
}

TEST(LodOctree, ManyPiecesAreAsExact) {
  const std::string dir = temp_path("pieces");
  const auto pts = make_points(60000, Shape::Cube, 11);
  LodBuildOptions o = small_opts();
  o.memory_points = 1500;  // forces dozens of pieces and nested partitions
  const LodBuildStats st = build(dir, pts, o);
  EXPECT_LE(st.peak_points_in_memory, 4 * o.memory_points + (size_t(1) << 21) + 100000)
      << "a build is bounded by its pieces, not by the cloud";
  verify(dir, pts, 200);
  remove_tree(dir);
}

TEST(LodOctree, RebuildIsByteIdentical) {
  const auto pts = make_points(20000, Shape::Plane, 3);
  LodBuildOptions o = small_opts();
  o.memory_points = 2000;
  const std::string a = temp_path("det_a"), b = temp_path("det_b");
  build(a, pts, o, 1000);
  build(b, pts, o, 333);  // batching does not matter
  for (const char* f : {"hierarchy.bin", "points.bin", "lod.json"})
    EXPECT_TRUE(read_file(a + "/" + f) == read_file(b + "/" + f)) << f;
  remove_tree(a);
  remove_tree(b);
}

TEST(LodOctree, OddShapes) {
  struct Case { const char* name; size_t n; Shape s; };
  for (const Case c : {Case{"one", 1, Shape::Cube}, Case{"same", 5000, Shape::Same},
                       Case{"plane", 5000, Shape::Plane}, Case{"line", 5000, Shape::Line}}) {
    SCOPED_TRACE(c.name);
    const std::string dir = temp_path(std::string("odd_") + c.name);
    const auto pts = make_points(c.n, c.s);
    for (size_t mem : {size_t(100000), size_t(300)}) {
      LodBuildOptions o = small_opts();
      o.memory_points = mem;
      build(dir, pts, o);  // the second build replaces the first
      verify(dir, pts, 200);
    }
    remove_tree(dir);
  }
}

TEST(LodOctree, DamagedFoldersNameTheFile) {
  const std::string dir = temp_path("damaged");
  const auto pts = make_points(5000, Shape::Cube);
  build(dir, pts, small_opts());
  const std::string pts_path = dir + "/points.bin", hier_path = dir + "/hierarchy.bin",
                    json_path = dir + "/lod.json";
  const std::string pts_ok = read_file(pts_path), hier_ok = read_file(hier_path), json_ok = read_file(json_path);

  // A flipped byte in a node: the read of that node fails, naming points.bin.
  {
    std::string d = pts_ok;
    d[d.size() / 2] ^= 0x40;
    write_file(pts_path, d);
    LodOctree t(dir);
    std::vector<LodPoint> out;
    std::string err;
    for (size_t i = 0; i < t.nodes().size() && err.empty(); ++i)
      err = error_of([&] { t.read_node(i, out); });
    EXPECT_NE(err.find(pts_path), std::string::npos) << err;
    EXPECT_NE(err.find("checksum"), std::string::npos) << err;
    write_file(pts_path, pts_ok);
  }
  // points.bin too short.
  write_file(pts_path, pts_ok.substr(0, pts_ok.size() - 16));
  std::string err = error_of([&] { LodOctree t(dir); });
  EXPECT_NE(err.find(pts_path), std::string::npos) << err;
  EXPECT_NE(err.find("too short"), std::string::npos) << err;
  write_file(pts_path, pts_ok);
  // A truncated hierarchy.
  write_file(hier_path, hier_ok.substr(0, hier_ok.size() - 30));
  err = error_of([&] { LodOctree t(dir); });
  EXPECT_NE(err.find(hier_path), std::string::npos) << err;
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;
  // A flipped byte in the hierarchy.
  {
    std::string d = hier_ok;
    d[120] ^= 1;
    write_file(hier_path, d);
    err = error_of([&] { LodOctree t(dir); });
    EXPECT_NE(err.find(hier_path), std::string::npos) << err;
    EXPECT_NE(err.find("checksum"), std::string::npos) << err;
  }
  // Another version, in the binary and in lod.json.
  {
    std::string d = hier_ok;
    d[8] = 2;
    write_file(hier_path, d);
    err = error_of([&] { LodOctree t(dir); });
    EXPECT_NE(err.find(hier_path), std::string::npos) << err;
    EXPECT_NE(err.find("version 2"), std::string::npos) << err;
    write_file(hier_path, hier_ok);
    std::string j = json_ok;
    const size_t at = j.find("\"version\": 1");
    ASSERT_NE(at, std::string::npos);
    j.replace(at, 12, "\"version\": 7");
    write_file(json_path, j);
    err = error_of([&] { LodOctree t(dir); });
    EXPECT_NE(err.find(json_path), std::string::npos) << err;
    EXPECT_NE(err.find("version 7"), std::string::npos) << err;
    write_file(json_path, json_ok);
  }
  // An inconsistent node graph with a valid checksum: the root's subtree count off by one,
  // then a child index out of range (layout: map/src/lod_format.h).
  for (int field : {40, 4}) {
    std::string d = hier_ok;
    const size_t rec = 104 + size_t(field);  // node 0's record
    if (field == 40) {
      uint64_t v;
      std::memcpy(&v, &d[rec], 8);
      ++v;
      std::memcpy(&d[rec], &v, 8);
    } else {
      const uint32_t v = 0x7fffffff;
      std::memcpy(&d[rec], &v, 4);
    }
    const uint64_t crc = ffvo::crc32c(d.data(), d.size() - 8);
    std::memcpy(&d[d.size() - 8], &crc, 8);
    write_file(hier_path, d);
    err = error_of([&] { LodOctree t(dir); });
    EXPECT_NE(err.find(hier_path), std::string::npos) << err;
    EXPECT_NE(err.find("inconsistent node graph"), std::string::npos) << err;
  }
  write_file(hier_path, hier_ok);
  EXPECT_NO_THROW(LodOctree t(dir));
  remove_tree(dir);
}

TEST(LodOctree, ForeignAndMissingFolders) {
  const std::string missing = temp_path("nowhere");
  std::string err = error_of([&] { LodOctree t(missing); });
  EXPECT_NE(err.find(missing), std::string::npos) << err;

  const std::string foreign = temp_path("foreign");
  mkdir(foreign.c_str(), 0755);
  write_file(foreign + "/notes.txt", "hello");
  err = error_of([&] { LodOctree t(foreign); });
  EXPECT_NE(err.find(foreign), std::string::npos) << err;
  EXPECT_NE(err.find("not a LOD folder"), std::string::npos) << err;
  write_file(foreign + "/lod.json", "{\"format\": \"potree\", \"version\": 2}");
  err = error_of([&] { LodOctree t(foreign); });
  EXPECT_NE(err.find(foreign + "/lod.json"), std::string::npos) << err;
  EXPECT_NE(err.find("not a LOD folder"), std::string::npos) << err;
  remove_tree(foreign);
}

TEST(LodBuilder, NonFinitePointNamesItsIndex) {
  const std::string dir = temp_path("nonfinite");
  LodBuilder b(dir, small_opts());
  auto pts = make_points(100, Shape::Cube);
  b.add(pts.data(), pts.size());
  pts[37].y = std::nanf("");
  const std::string err = error_of([&] { b.add(pts.data(), pts.size()); });
  EXPECT_NE(err.find("point 137 "), std::string::npos) << err;
}

TEST(LodBuilder, UnfinishedBuilderLeavesNothing) {
  const std::string parent = temp_path("unfinished");
  mkdir(parent.c_str(), 0755);
  {
    LodBuilder b(parent + "/out", small_opts());
    const auto pts = make_points(3000, Shape::Cube);
    b.add(pts.data(), pts.size());
    EXPECT_FALSE(list_dir(parent).empty());  // the work folder exists meanwhile
  }
  EXPECT_TRUE(list_dir(parent).empty());
  // A failed finish (no points) leaves nothing either.
  {
    LodBuilder b(parent + "/out", small_opts());
    EXPECT_THROW(b.finish(), ffvo::Error);
  }
  EXPECT_TRUE(list_dir(parent).empty());
  rmdir(parent.c_str());
}

TEST(LodBuilder, RefusesToReplaceWhatIsNotALodFolder) {
  const std::string dir = temp_path("users");
  mkdir(dir.c_str(), 0755);
  write_file(dir + "/precious.txt", "keep me");
  std::string err = error_of([&] { LodBuilder b(dir, small_opts()); });
  EXPECT_NE(err.find(dir), std::string::npos) << err;
  EXPECT_NE(err.find("not a LOD folder"), std::string::npos) << err;
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"precious.txt"});
  EXPECT_EQ(read_file(dir + "/precious.txt"), "keep me");
  remove_tree(dir);
  // A plain file in the way, likewise.
  write_file(dir, "a file");
  err = error_of([&] { LodBuilder b(dir, small_opts()); });
  EXPECT_NE(err.find("not a LOD folder"), std::string::npos) << err;
  EXPECT_EQ(read_file(dir), "a file");
  std::remove(dir.c_str());
}

TEST(LodBuilder, ReplacesAnExistingLodFolder) {
  const std::string dir = temp_path("replace");
  build(dir, make_points(1000, Shape::Cube, 1), small_opts());
  const auto pts = make_points(4000, Shape::Plane, 2);
  build(dir, pts, small_opts());
  verify(dir, pts, 200);
  // Nothing but the folder itself is left next to it.
  const std::string parent = std::string(FFVO_BINARY_DIR);
  for (const std::string& n : list_dir(parent))
    EXPECT_EQ(n.find("test_lod_" + std::to_string(getpid()) + "_replace."), std::string::npos) << n;
  remove_tree(dir);
}

TEST(LodBuilder, BadOptions) {
  LodBuildOptions o = small_opts();
  o.memory_points = 10;
  EXPECT_THROW(LodBuilder(temp_path("opts"), o), ffvo::Error);
  o = small_opts();
  o.grid = 0;
  EXPECT_THROW(LodBuilder(temp_path("opts"), o), ffvo::Error);
}

TEST(LodBuilder, RemovesWorkFoldersOfDeadBuilders) {
  const std::string parent = temp_path("stale");
  mkdir(parent.c_str(), 0755);
  // A process that has exited: its pid names a builder killed mid-build.
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  ASSERT_GT(dead, 0);
  int status = 0;
  waitpid(dead, &status, 0);
  const std::string stale = parent + "/out.lodtmp." + std::to_string(dead) + ".0";
  const std::string live = parent + "/out.lodtmp." + std::to_string(getppid()) + ".0";  // alive
  const std::string other = parent + "/other.lodtmp." + std::to_string(dead) + ".0";      // another output's
  for (const std::string& d : {stale, live, other}) {
    mkdir(d.c_str(), 0755);
    write_file(d + "/spill.bin", "x");
  }
  build(parent + "/out", make_points(100, Shape::Cube), small_opts());
  EXPECT_EQ(list_dir(parent), (std::vector<std::string>{"other.lodtmp." + std::to_string(dead) + ".0", "out",
                                                        "out.lodtmp." + std::to_string(getppid()) + ".0"}));
  for (const std::string& d : {live, other, parent + "/out"}) remove_tree(d);
  rmdir(parent.c_str());
}
