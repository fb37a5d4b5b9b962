// Feeding the LOD builder: a streamed binary PLY gives the same folder as the same cloud added
// from memory; hand-written PLYs with other property orders and types read right; a truncated
// or non-finite PLY is an error naming the file.
#include <dirent.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "ffvo/map/cloud_io.h"
#include "ffvo/map/lod_cloud.h"
#include "ffvo/runtime/error.h"
#include "lod_test_files.h"

using namespace ffvo::map;
using lod_test::error_of;
using lod_test::read_file;
using lod_test::remove_tree;

namespace {

std::string temp_path(const std::string& name) { return lod_test::temp_path("test_lodc_", name); }

Cloud random_cloud(size_t n) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  Cloud c;
  for (size_t i = 0; i < n; ++i) {
    c.positions.emplace_back(u(rng), u(rng), u(rng) * 0.1f);
    c.colors.push_back({uint8_t(rng()), uint8_t(rng()), uint8_t(rng())});
    c.confidence.push_back(float(rng() % 1000) / 999.0f);
    c.frame.push_back(int32_t(i));
  }
  return c;
}

LodBuildOptions opts() {
  LodBuildOptions o;
  o.grid = 16;
  o.leaf_points = 500;
  o.memory_points = 3000;
  return o;
}

std::vector<LodPoint> all_points(const std::string& dir) {
  LodOctree t(dir);
  std::vector<LodPoint> v;
  for (size_t i = 0; i < t.nodes().size(); ++i) t.read_node(i, v);
  return v;
}

}  // namespace

TEST(LodCloud, StreamedPlyEqualsCloudInMemory) {
  const Cloud c = random_cloud(20000);
  const std::string ply = temp_path("c.ply"), a = temp_path("a"), b = temp_path("b");
  write_cloud(ply, c);
  ASSERT_TRUE(is_binary_le_ply(ply));
  {
    LodBuilder lb(a, opts());
    EXPECT_EQ(add_ply_streaming(lb, ply, 1234), c.size());
    lb.finish();
  }
  {
    LodBuilder lb(b, opts());
    add_cloud(lb, c);
    lb.finish();
  }
  for (const char* f : {"hierarchy.bin", "points.bin", "lod.json"})
    EXPECT_TRUE(read_file(a + "/" + f) == read_file(b + "/" + f)) << f;
  LodOctree t(a);
  EXPECT_TRUE(t.info().has_colour);
  EXPECT_TRUE(t.info().has_confidence);
  // Point 0 survives with its attributes.
  bool found = false;
  for (const LodPoint& p : all_points(a))
    if (p.x == c.positions[0].x() && p.y == c.positions[0].y() && p.z == c.positions[0].z()) {
      found = true;
      EXPECT_EQ(p.r, c.colors[0][0]);
      EXPECT_EQ(p.b, c.colors[0][2]);
      EXPECT_EQ(p.confidence, uint8_t(std::lround(double(c.confidence[0]) * 255.0)));
    }
  EXPECT_TRUE(found);
  std::remove(ply.c_str());
  remove_tree(a);
  remove_tree(b);
}

TEST(LodCloud, OtherPropertyOrdersAndTypes) {
  // z, a padding int, x as double, y, then blue green red as uchar; no confidence.
  const std::string ply = temp_path("odd.ply"), out = temp_path("odd");
  {
    std::ofstream f(ply, std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\ncomment hand-made\nelement vertex 3\n"
         "property float z\nproperty int pad\nproperty double x\nproperty float y\n"
         "property uchar blue\nproperty uchar green\nproperty uchar red\n"
         "element face 0\nproperty list uchar int vertex_indices\nend_header\n";
    for (int i = 0; i < 3; ++i) {
      const float z = 10.0f + float(i), y = -1.0f * float(i);
      const int32_t pad = 99;
      const double x = 0.5 + i;
      const uint8_t bgr[3] = {uint8_t(i), uint8_t(10 + i), uint8_t(200 + i)};
      f.write(reinterpret_cast<const char*>(&z), 4);
      f.write(reinterpret_cast<const char*>(&pad), 4);
      f.write(reinterpret_cast<const char*>(&x), 8);
      f.write(reinterpret_cast<const char*>(&y), 4);
      f.write(reinterpret_cast<const char*>(bgr), 3);
    }
  }
  LodBuilder lb(out, opts());
  EXPECT_EQ(add_ply_streaming(lb, ply), 3u);
  lb.finish();
  LodOctree t(out);
  EXPECT_TRUE(t.info().has_colour);
  EXPECT_FALSE(t.info().has_confidence);
  std::vector<LodPoint> v = all_points(out);
  ASSERT_EQ(v.size(), 3u);
  std::sort(v.begin(), v.end(), [](const LodPoint& a, const LodPoint& b) { return a.x < b.x; });
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(v[i].x, float(0.5 + i));
    EXPECT_EQ(v[i].y, -1.0f * float(i));
    EXPECT_EQ(v[i].z, 10.0f + float(i));
    EXPECT_EQ(v[i].r, 200 + i);
    EXPECT_EQ(v[i].g, 10 + i);
    EXPECT_EQ(v[i].b, i);
  }
  std::remove(ply.c_str());
  remove_tree(out);
}

TEST(LodCloud, DamagedPlyNamesTheFile) {
  const Cloud c = random_cloud(500);
  const std::string ply = temp_path("bad.ply"), out = temp_path("bad");
  write_cloud(ply, c);
  const std::string ok = read_file(ply);
  {
    std::ofstream f(ply, std::ios::binary | std::ios::trunc);
    f << ok.substr(0, ok.size() - 100);
  }
  {
    LodBuilder lb(out, opts());
    const std::string err = error_of([&] { add_ply_streaming(lb, ply); });
    EXPECT_NE(err.find(ply), std::string::npos) << err;
    EXPECT_NE(err.find("truncated"), std::string::npos) << err;
  }
  // A NaN vertex: its index in the message.
  {
    std::string d = ok;
    const size_t data = d.find("end_header\n") + 11;
    const size_t stride = (d.size() - data) / c.size();
    const float nan = std::nanf("");
    std::memcpy(&d[data + 7 * stride + 4], &nan, 4);  // vertex 7's y
    std::ofstream f(ply, std::ios::binary | std::ios::trunc);
    f << d;
  }
  {
    LodBuilder lb(out, opts());
    const std::string err = error_of([&] { add_ply_streaming(lb, ply); });
    EXPECT_NE(err.find(ply), std::string::npos) << err;
    EXPECT_NE(err.find("vertex 7 "), std::string::npos) << err;
  }
  {
    std::ofstream f(ply, std::ios::trunc);
    f << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n";
  }
  EXPECT_FALSE(is_binary_le_ply(ply));
  std::remove(ply.c_str());
  // Nothing was built.
  EXPECT_NE(error_of([&] { LodOctree t(out); }), "");
}
