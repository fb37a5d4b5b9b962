// Whole sequences: determinism, the file formats, and that depth, poses and calibration agree
// with each other across frames.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/LU>

#include "ffvo/model/image_io.h"
#include "ffvo/runtime/error.h"
#include "ffvo/synth/sequence.h"
#include "synth_test_context.h"

using namespace ffvo::synth;
namespace fs = std::filesystem;

namespace {

std::string temp_root() {
  static std::string root = [] {
    std::string r = fs::temp_directory_path().string() + "/ffvo_synth_test_" + std::to_string(::getpid());
    fs::create_directories(r);
    return r;
  }();
  return root;
}

// Removes the sequences this binary wrote when the run ends.
struct RemoveTempRoot : ::testing::Environment {
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(temp_root(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const remove_temp_root =
    ::testing::AddGlobalTestEnvironment(new RemoveTempRoot);

std::string read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A PNG's stored layout from its IHDR chunk (bytes 24 and 25), read here rather than through
// the decoder, which converts: {bit depth, colour type (0 grey, 2 RGB)}.
std::pair<int, int> png_layout(const std::string& path) {
  const std::string b = read(path);
  if (b.size() < 26 || b.compare(12, 4, "IHDR") != 0) return {-1, -1};
  return {uint8_t(b[24]), uint8_t(b[25])};
}

SequenceOptions small(const std::string& name, uint64_t seed, Split split, int frames = 4) {
  SequenceOptions o;
  o.out = temp_root() + "/" + name;
  o.seed = seed;
  o.split = split;
  o.frames = frames;
  o.width = 96;
  o.height = 32;
  return o;
}

std::vector<std::vector<double>> numbers_per_line(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<double> r;
    double v;
    while (ls >> v) r.push_back(v);
    rows.push_back(r);
  }
  return rows;
}

const SequenceOptions& reference_sequence() {
  static SequenceOptions o = [] {
    SequenceOptions s = small("ref", 7, Split::kTrain, 12);
    s.route = RouteKind::kCity;
    s.route_given = true;
    generate_sequence(synth_test_context(), s);
    return s;
  }();
  return o;
}

}  // namespace

TEST(SynthSequence, SameSeedIsByteIdenticalDifferentSeedsDiffer) {
  auto& ctx = synth_test_context();
  SequenceOptions a = small("a", 3, Split::kTrain), b = small("b", 3, Split::kTrain);
  SequenceOptions c = small("c", 4, Split::kTrain), t = small("t", 3, Split::kTest);
  for (auto* o : {&a, &b, &c, &t}) generate_sequence(ctx, *o);
  for (const char* f : {"calib.txt", "poses.txt", "times.txt", "synth.txt"})
    EXPECT_EQ(read(a.out + "/" + f), read(b.out + "/" + f)) << f;
  for (int k = 0; k < a.frames; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", k);
    for (const char* sub : {"image_2", "depth", "sky"})
      ASSERT_EQ(read(a.out + "/" + sub + "/" + name), read(b.out + "/" + sub + "/" + name)) << sub << "/" << name;
    EXPECT_NE(read(a.out + "/image_2/" + name), read(c.out + "/image_2/" + name));
    EXPECT_NE(read(a.out + "/image_2/" + name), read(t.out + "/image_2/" + name)) << "test split repeats train";
  }
  EXPECT_NE(stream_seed(3, Split::kTrain), stream_seed(3, Split::kTest));
}

TEST(SynthSequence, FilesHaveKittiFormats) {
  const SequenceOptions& o = reference_sequence();
  EXPECT_FALSE(fs::exists(o.out + ".partial"));
  auto calib = numbers_per_line(read(o.out + "/calib.txt"));
  ASSERT_EQ(calib.size(), 4u);
  std::string calib_text = read(o.out + "/calib.txt");
  ASSERT_NE(calib_text.find("P2: "), std::string::npos);
  // P2 = [fx 0 cx 0; 0 fy cy 0; 0 0 1 0], fx from the 82-degree horizontal field of view.
  std::istringstream p2(calib_text.substr(calib_text.find("P2: ") + 4));
  double P[12];
  for (double& v : P) p2 >> v;
  EXPECT_NEAR(P[0], 0.5 * o.width / std::tan(41.0 * M_PI / 180), 1e-6);
  EXPECT_NEAR(P[2], 0.5 * (o.width - 1), 1e-9);
  EXPECT_NEAR(P[6], 0.5 * (o.height - 1), 1e-9);
  EXPECT_EQ(P[10], 1.0);

  auto poses = numbers_per_line(read(o.out + "/poses.txt"));
  ASSERT_EQ(int(poses.size()), o.frames);
  for (size_t k = 0; k < poses.size(); ++k) {
    ASSERT_EQ(poses[k].size(), 12u) << "line " << k + 1;
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = poses[k][size_t(r * 4 + c)];
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-7);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-7);
    if (k == 0) {
      EXPECT_NEAR((R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    }
    if (k > 0) {  // moving forward (+z) at no more than 15 m/s, staying near the camera height
      Eigen::Vector3d t(poses[k][3], poses[k][7], poses[k][11]), t0(poses[k - 1][3], poses[k - 1][7], poses[k - 1][11]);
      EXPECT_LE((t - t0).norm(), 15.0 / o.fps + 1e-6);
      EXPECT_LT(std::fabs(t.y()), 0.3) << "the camera stays at its height above the road";
    }
  }
  auto times = numbers_per_line(read(o.out + "/times.txt"));
  ASSERT_EQ(int(times.size()), o.frames);
  for (size_t k = 0; k < times.size(); ++k) EXPECT_NEAR(times[k][0], k / o.fps, 1e-9);

  for (int k = 0; k < o.frames; k += 5) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", k);
    EXPECT_EQ(png_layout(o.out + "/image_2/" + name), std::make_pair(8, 2)) << "8-bit RGB";
    EXPECT_EQ(png_layout(o.out + "/depth/" + name), std::make_pair(16, 0)) << "16-bit grey";
    EXPECT_EQ(png_layout(o.out + "/sky/" + name), std::make_pair(8, 0)) << "8-bit grey";
    ffvo::model::RgbImage img = ffvo::model::read_image(o.out + "/image_2/" + name);
    ffvo::model::Grey16Image dep = ffvo::model::read_png_grey16(o.out + "/depth/" + name);
    ffvo::model::RgbImage sky = ffvo::model::read_image(o.out + "/sky/" + name);  // grey -> RGB
    ASSERT_EQ(img.width, o.width);
    ASSERT_EQ(dep.height, o.height);
    ASSERT_EQ(sky.rgb.size(), 3 * dep.samples.size());
    int n_sky = 0, n_valid = 0;
    for (size_t i = 0; i < dep.samples.size(); ++i) {
      ASSERT_TRUE(sky.rgb[3 * i] == 0 || sky.rgb[3 * i] == 255);
      if (sky.rgb[3 * i] == 255) {
        ++n_sky;
        ASSERT_EQ(dep.samples[i], 0) << "sky pixel with depth";
      }
      n_valid += dep.samples[i] > 0;
    }
    EXPECT_GT(n_valid, int(dep.samples.size()) / 2) << "a street view is mostly geometry";
    // Bottom row is road, never sky.
    for (int u = 0; u < o.width; ++u) EXPECT_EQ(sky.rgb[3 * size_t((o.height - 1) * o.width + u)], 0);
    (void)n_sky;
  }
}

TEST(SynthSequence, DepthPosesAndCalibAgreeAcrossFrames) {
  // Back-project frame 0's depth with the calibration, move the points with the poses into a
  // later frame and compare with that frame's depth. Occlusions and edges disagree, so most
  // (not all) points must agree to a few centimetres.
  const SequenceOptions& o = reference_sequence();
  std::string calib_text = read(o.out + "/calib.txt");
  std::istringstream p2(calib_text.substr(calib_text.find("P2: ") + 4));
  double P[12];
  for (double& v : P) p2 >> v;
  const double fx = P[0], cx = P[2], fy = P[5], cy = P[6];
  auto poses = numbers_per_line(read(o.out + "/poses.txt"));
  auto pose = [&](int k) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = poses[size_t(k)][size_t(r * 4 + c)];
    return T;
  };
  auto depth = [&](int k) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", k);
    return ffvo::model::read_png_grey16(o.out + "/depth/" + name);
  };
  const int a = 0;
  // A later frame that moved at least 1 m (the car may start from rest).
  int b = 1;
  while (b + 1 < o.frames && (pose(b).block<3, 1>(0, 3) - pose(a).block<3, 1>(0, 3)).norm() < 1.0) ++b;
  ffvo::model::Grey16Image da = depth(a), db = depth(b);
  Eigen::Matrix4d T_ba = pose(b).inverse() * pose(a);
  int tested = 0, agree = 0;
  for (int v = 0; v < o.height; ++v)
    for (int u = 0; u < o.width; ++u) {
      double z = da.samples[size_t(v * o.width + u)] / 256.0;
      if (z <= 0 || z > 60) continue;
      Eigen::Vector4d p((u - cx) / fx * z, (v - cy) / fy * z, z, 1.0);
      Eigen::Vector4d q = T_ba * p;
      if (q.z() < 1) continue;
      double ub = fx * q.x() / q.z() + cx, vb = fy * q.y() / q.z() + cy;
      // The predicted depth must lie between the depths at the four pixel centres around the
      // predicted position: at 96x32 one pixel row of road spans up to 25 % of depth, so
      // comparing with the nearest pixel alone would fail correct data.
      int u0 = int(std::floor(ub)), v0 = int(std::floor(vb));
      if (u0 < 0 || v0 < 0 || u0 + 1 >= o.width || v0 + 1 >= o.height) continue;
      double lo = 1e30, hi = -1e30;
      for (int dv = 0; dv <= 1; ++dv)
        for (int du = 0; du <= 1; ++du) {
          double zb = db.samples[size_t((v0 + dv) * o.width + u0 + du)] / 256.0;
          lo = std::min(lo, zb), hi = std::max(hi, zb);
        }
      ++tested;
      const double tol = 0.01 * q.z() + 0.02;
      agree += q.z() >= lo - tol && q.z() <= hi + tol;
    }
  ASSERT_GT(tested, 200);
  EXPECT_GT(double(agree) / tested, 0.9) << agree << " of " << tested << " points agree (frames " << a << ", " << b << ")";
}

TEST(SynthSequence, BadSettingsAndUnwritableFolderAreClearErrors) {
  auto& ctx = synth_test_context();
  SequenceOptions o = small("bad", 1, Split::kTrain);
  o.width = 8;
  EXPECT_THROW(validate(o), ffvo::Error);
  o = small("bad", 1, Split::kTrain);
  o.supersample = 2;
  EXPECT_THROW(validate(o), ffvo::Error);
  o = small("bad", 1, Split::kTrain);
  o.out = "/proc/ffvo_synth_cannot_write_here/seq";
  try {
    generate_sequence(ctx, o);
    FAIL() << "wrote into /proc";
  } catch (const ffvo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/ffvo_synth_cannot_write_here"), std::string::npos) << e.what();
  }
  // An existing folder is not replaced unless asked, and never when it is not a sequence.
  o = small("exists", 1, Split::kTrain, 1);
  fs::create_directories(o.out);
  EXPECT_THROW(generate_sequence(ctx, o), ffvo::Error);
  o.overwrite = true;
  EXPECT_THROW(generate_sequence(ctx, o), ffvo::Error);
}
