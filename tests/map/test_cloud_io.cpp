// PLY and PCD through Open3D: a round trip keeps positions, colours, confidence and frame.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <utility>

#include "ffvo/map/cloud_io.h"
#include "ffvo/runtime/error.h"

using namespace ffvo::map;

namespace {

std::string temp_path(const std::string& name) {
  return std::string(FFVO_BINARY_DIR) + "/test_map_" + std::to_string(getpid()) + "_" + name;
}

Cloud random_cloud(size_t n) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(-500.0f, 500.0f);
  Cloud c;
  for (size_t i = 0; i < n; ++i) {
    c.positions.emplace_back(u(rng), u(rng), u(rng) * 0.01f);
    c.colors.push_back({uint8_t(rng()), uint8_t(rng()), uint8_t(rng())});
    c.confidence.push_back(float(rng() % 1000) / 999.0f);
    c.frame.push_back(int32_t(rng() % 4500));
  }
  return c;
}

// Writes `content` to `path` and expects read_cloud to refuse it with a message naming the
// file and containing `needle`.
void expect_refused(const std::string& path, const std::string& content, const std::string& needle) {
  std::ofstream(path, std::ios::binary) << content;
  try {
    read_cloud(path);
    ADD_FAILURE() << "no error for: " << content;
  } catch (const ffvo::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(needle), std::string::npos) << m;
  }
}

}  // namespace

TEST(CloudIo, PlyRoundTripIsExact) {
  const Cloud c = random_cloud(1000);
  const std::string path = temp_path("rt.ply");
  write_cloud(path, c);
  std::ifstream f(path, std::ios::binary);
  std::string header((std::istreambuf_iterator<char>(f)), {});
  EXPECT_NE(header.find("format binary_little_endian"), std::string::npos);
  EXPECT_NE(header.find("property float confidence"), std::string::npos);
  const Cloud r = read_cloud(path);
  std::remove(path.c_str());
  ASSERT_EQ(r.size(), c.size());
  ASSERT_EQ(r.colors.size(), c.size());
  ASSERT_EQ(r.confidence.size(), c.size());
  ASSERT_EQ(r.frame.size(), c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    ASSERT_EQ(r.positions[i], c.positions[i]) << i;
    ASSERT_EQ(r.colors[i], c.colors[i]) << i;
    ASSERT_EQ(r.confidence[i], c.confidence[i]) << i;
    ASSERT_EQ(r.frame[i], c.frame[i]) << i;
  }
}

TEST(CloudIo, PcdRoundTripKeepsPositionsAndColours) {
  const Cloud c = random_cloud(300);
  const std::string path = temp_path("rt.pcd");
  write_cloud(path, c);
  const Cloud r = read_cloud(path);
  std::remove(path.c_str());
  ASSERT_EQ(r.size(), c.size());
  ASSERT_EQ(r.colors.size(), c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    ASSERT_EQ(r.positions[i], c.positions[i]) << i;
    ASSERT_EQ(r.colors[i], c.colors[i]) << i;
  }
}

TEST(CloudIo, BadFilesAreClearErrors) {
  const Cloud c = random_cloud(10);
  auto message = [](auto fn) {
    try {
      fn();
    } catch (const ffvo::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { write_cloud(temp_path("x.xyz"), c); }).find("unknown point-cloud format"),
            std::string::npos);
  EXPECT_NE(message([&] { read_cloud("/nonexistent/cloud.ply"); }).find("/nonexistent/cloud.ply"),
            std::string::npos);
  Cloud empty;
  EXPECT_NE(message([&] { write_cloud(temp_path("e.ply"), empty); }).find("no points"),
            std::string::npos);
  Cloud bad = c;
  bad.positions[3].y() = std::nanf("");
  EXPECT_NE(message([&] { write_cloud(temp_path("n.ply"), bad); }).find("point 3 is not finite"),
            std::string::npos);
  const std::string garbage = temp_path("garbage.ply");
  std::ofstream(garbage) << "this is not a ply file\n";
  EXPECT_NE(message([&] { read_cloud(garbage); }).find(garbage), std::string::npos);
  std::remove(garbage.c_str());
}

// Open3D throws std::runtime_error for some malformed PCD headers (here a float field of SIZE 2;
// fuzz/fuzz_cloud found it with SIZE 40, which the header check now refuses first); that must reach the user as an ffvo::Error naming the file, not as an
// "internal error" with Open3D's colour codes and source location.
TEST(CloudIo, Open3dExceptionsBecomeErrorsNamingTheFile) {
  const std::string pcd = temp_path("bad_size.pcd");
  std::ofstream(pcd) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nCOUNT 1 1 1\n"
                        "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n";
  try {
    read_cloud(pcd);
    FAIL() << "no error";
  } catch (const ffvo::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(pcd), std::string::npos) << m;
    EXPECT_NE(m.find("Unsupported data type"), std::string::npos) << m;
    EXPECT_EQ(m.find('\x1b'), std::string::npos) << m;
    EXPECT_EQ(m.find(".cpp:"), std::string::npos) << m;
  }
  std::remove(pcd.c_str());
}

TEST(CloudIo, StatisticalOutlierRemovalDropsFarPoints) {
  Cloud c;
  for (int x = 0; x < 30; ++x)
    for (int y = 0; y < 30; ++y) {
      c.positions.emplace_back(x * 0.1f, y * 0.1f, 0.0f);
      c.confidence.push_back(0.5f);
    }
  c.positions.emplace_back(1.5f, 1.5f, 40.0f);
  c.confidence.push_back(0.9f);
  c.positions.emplace_back(-30.0f, 1.0f, 0.0f);
  c.confidence.push_back(0.8f);
  const Cloud r = remove_statistical_outliers(c, 10, 2.0);
  EXPECT_EQ(r.size(), 900u);
  ASSERT_EQ(r.confidence.size(), r.size());
  for (size_t i = 0; i < r.size(); ++i) {
    ASSERT_EQ(r.positions[i].z(), 0.0f);
    ASSERT_EQ(r.confidence[i], 0.5f);
  }
}

// The PCD header is checked before Open3D reads the file: Open3D 0.16 leaves the point count
// uninitialised when WIDTH / HEIGHT / POINTS are missing and allocates whatever count a header
// declares (fuzz/fuzz_cloud). Each case is an error naming the file and the header's problem.
TEST(CloudIo, PcdHeaderMustDeclareWhatTheFileHolds) {
  const std::string pcd = temp_path("header.pcd");
  const std::string head = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  const std::pair<std::string, std::string> cases[] = {
      {head + "VIEWPOINT 0 0 0 1 0 0 0\nDATA ascii\n1 2 3\n", "WIDTH, HEIGHT and POINTS are required"},
      {head + "WIDTH 2\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n", "differs from POINTS"},
      {head + "WIDTH 1000000000\nHEIGHT 1\nPOINTS 1000000000\nDATA ascii\n1 2 3\n", "declares 1000000000 points"},
      {head + "WIDTH 1000\nHEIGHT 1\nPOINTS 1000\nDATA binary\n123456789012", "declares 1000 points"},
      {"# .PCD v0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "same number of fields"},
  };
  for (const auto& c : cases) expect_refused(pcd, c.first, c.second);
  // A binary PLY shorter than its declared vertices is refused before Open3D allocates them.
  const std::string ply = temp_path("short.ply");
  std::ofstream(ply, std::ios::binary) << "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\n"
                                          "property float x\nproperty float y\nproperty float z\nend_header\n"
                                       << std::string(24, '\0');
  try {
    read_cloud(ply);
    ADD_FAILURE() << "no error for the short PLY";
  } catch (const ffvo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  // A property line without type and name crashed Open3D's PLY reader (SIGSEGV).
  std::ofstream(ply, std::ios::binary) << "ply\nformat binary_little_endian 1.0\nelement vertex 1\n"
                                          "property float x\nproperty float y\nproperty float z\nproperty\n"
                                          "end_header\n"
                                       << std::string(16, '\0');
  try {
    read_cloud(ply);
    ADD_FAILURE() << "no error for the bare property line";
  } catch (const ffvo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("PLY header line 7"), std::string::npos) << e.what();
  }
  std::remove(pcd.c_str());
  std::remove(ply.c_str());
}

// Open3D reads a PLY without z, or with some colour channels, and a PCD with repeated header lines
// or without z, and fills what is missing with uninitialised memory (valgrind over fuzz_cloud's
// corpus): silently wrong points. Each is an error naming the file.
TEST(CloudIo, MissingOrRepeatedFieldsAreErrors) {
  const std::string ply = temp_path("fields.ply");
  auto ply_with = [](const std::string& props, int record_bytes) {
    return "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + props + "end_header\n" +
           std::string(size_t(record_bytes), '\0');
  };
  const std::pair<std::string, std::string> ply_cases[] = {
      {ply_with("property float x\nproperty float y\n", 8), "no property 'z'"},
      {ply_with("property float x\nproperty int32 y\nproperty uchar red\n", 9), "no property 'z'"},
      {ply_with("property float x\nproperty float y\nproperty float z\nproperty uchar green\nproperty uchar blue\n", 14),
       "not all three"},
      {ply_with("property float x\nproperty float y\nproperty float z\nproperty float y\n", 16), "'y' appears twice"},
      {ply_with("property float x\nproperty float y\nproperty float z\nproperty float normals\n", 16),
       "may not be called 'normals'"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
       "element vertex 2\nproperty float x\nend_header\n" + std::string(20, '\0'), "element 'vertex' appears twice"},
  };
  for (const auto& c : ply_cases) expect_refused(ply, c.first, c.second);
  const std::string pcd = temp_path("fields.pcd");
  const std::string tail = "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  const std::pair<std::string, std::string> pcd_cases[] = {
      {"FIELDS x y\nSIZE 4 4\nTYPE F F\n" + tail, "FIELDS has no 'z'"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nFIELDS x y z\n" + tail, "FIELDS appears twice"},
      {"FIELDS x y z\nSIZE 4 4 4\nSIZE 4 4 4\nTYPE F F F\n" + tail, "SIZE appears twice"},
      {"FIELDS x y x\nSIZE 4 4 4\nTYPE F F F\n" + tail, "field 'x' appears twice"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6pl\n",
       "row 2: '6pl' is not a number"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5\n", "row 2 has 2 values"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n4 5 6\n1 2 3 4 5 6 7 8 9",
       "row 3 has 9 values"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binaxry\n123456789012", "DATA 'binaxry'"},
      {"FIELDS x y z \x8e\nSIZE 4 4 4 4\nTYPE F F F F\n" + tail, "not printable ASCII"},
      // Open3D makes a field called "positions" its positions tensor (fuzz_cloud: a heap overrun).
      {"FIELDS x y z positions\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3 4\n5 6 7 8\n",
       "may not be called 'positions'"},
      {"FIELDS x y z colors\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n",
       "may not be called 'colors'"},
  };
  for (const auto& c : pcd_cases) expect_refused(pcd, "# .PCD v0.7\nVERSION 0.7\n" + c.first, c.second);
  // The round trip of what write_cloud writes still reads (x y z red green blue confidence frame).
  Cloud c;
  c.positions = {{1, 2, 3}};
  c.colors = {{{10, 20, 30}}};
  write_cloud(ply, c);
  EXPECT_EQ(read_cloud(ply).positions[0], c.positions[0]);
  std::remove(pcd.c_str());
  std::remove(ply.c_str());
}
