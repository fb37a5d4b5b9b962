// Trajectory readers: the shared evo/KITTI files parse completely, writers round-trip, and every
// kind of bad line is an error naming the file and the line.
#include "ffvo/postopt/trajectory_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "ffvo/runtime/error.h"
#include "../common/shared_data.h"

using namespace ffvo::postopt;

namespace {

const std::string kEvo = std::string(FFVO_SHARED_DIR) + "/data/evo_test_data/test/data/";

std::string temp_path(const std::string& name) {
  return testing::TempDir() + "/traj_" + std::to_string(getpid()) + "_" + name;
}

std::string write_text(const std::string& name, const std::string& text) {
  std::string p = temp_path(name);
  std::ofstream(p) << text;
  return p;
}

// Runs `f` and returns the ffvo::Error message (fails the test if nothing is thrown).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ffvo::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ffvo::Error thrown";
  return "";
}

}  // namespace

TEST(TrajectoryIo, ReadsSharedFilesCompletely) {
  FFVO_REQUIRE_SHARED("data");
  EXPECT_EQ(read_kitti(kEvo + "KITTI_00_gt.txt").size(), 4541u);
  Trajectory tum = read_tum(kEvo + "fr2_desk_groundtruth.txt");
  EXPECT_EQ(tum.size(), 20957u);  // 20960 lines, 3 comment lines
  EXPECT_DOUBLE_EQ(tum.timestamps[0], 1311868163.8697);
  Trajectory eu = read_euroc(kEvo + "V102_groundtruth.csv");
  EXPECT_EQ(eu.size(), 16702u);
  EXPECT_NEAR(eu.timestamps[0], 1403715524.907143168, 1e-6);
  EXPECT_NEAR(eu.position(0).x(), 0.515356, 1e-12);
  // q_w first in EuRoC: (0.161996, 0.789985, -0.205376, 0.554528)
  Eigen::Quaterniond q(eu.poses[0].linear());
  EXPECT_NEAR(std::abs(q.w()), 0.161996 / Eigen::Vector4d(0.161996, 0.789985, -0.205376, 0.554528).norm(), 1e-9);
}

TEST(TrajectoryIo, GuessesFormats) {
  FFVO_REQUIRE_SHARED("data");
  EXPECT_EQ(guess_trajectory_format(kEvo + "KITTI_00_ORB.txt"), TrajectoryFormat::kKitti);
  EXPECT_EQ(guess_trajectory_format(kEvo + "fr2_desk_ORB.txt"), TrajectoryFormat::kTum);
  EXPECT_EQ(guess_trajectory_format(kEvo + "V102_groundtruth.csv"), TrajectoryFormat::kEuroc);
  EXPECT_EQ(parse_trajectory_format("TUM"), TrajectoryFormat::kTum);
  EXPECT_NE(error_of([] { parse_trajectory_format("ply"); }).find("ply"), std::string::npos);
}

TEST(TrajectoryIo, WritersRoundTrip) {
  FFVO_REQUIRE_SHARED("data");
  Trajectory t = read_tum(kEvo + "freiburg1_xyz-rgbdslam.txt");
  for (auto fmt : {TrajectoryFormat::kKitti, TrajectoryFormat::kTum, TrajectoryFormat::kEuroc}) {
    std::string p = temp_path(std::string("rt.") + trajectory_format_name(fmt));
    write_trajectory(p, t, fmt);
    Trajectory back = read_trajectory(p, fmt);
    ASSERT_EQ(back.size(), t.size());
    for (size_t i = 0; i < t.size(); ++i) {
      EXPECT_LT((back.poses[i].matrix() - t.poses[i].matrix()).norm(), 1e-12);
      if (fmt != TrajectoryFormat::kKitti) {
        EXPECT_NEAR(back.timestamps[i], t.timestamps[i], 1e-6);
      }
    }
    std::remove(p.c_str());
  }
}

TEST(TrajectoryIo, BadLinesNameFileAndLine) {
  const std::string ok12 = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  struct Case { const char* name; std::string text; TrajectoryFormat fmt; const char* where; const char* what; };
  std::vector<Case> cases = {
      {"short.txt", ok12 + "1 0 0 0 0 1 0 0 0 0 1\n", TrajectoryFormat::kKitti, ":2:", "found 11"},
      {"nan.txt", ok12 + ok12 + "1 0 0 nan 0 1 0 0 0 0 1 0\n", TrajectoryFormat::kKitti, ":3:", "not finite"},
      {"inf.txt", "# c\n1 0 0 0 0 1 0 0 0 0 1 inf\n", TrajectoryFormat::kKitti, ":2:", "not finite"},
      {"word.txt", ok12 + "1 0 0 x 0 1 0 0 0 0 1 0\n", TrajectoryFormat::kKitti, ":2:", "not a number"},
      {"tum7.txt", "0 1 2 3 0 0 0 1\n1 1 2 3 0 0 1\n", TrajectoryFormat::kTum, ":2:", "found 7"},
      {"tumorder.txt", "2 1 2 3 0 0 0 1\n1 1 2 3 0 0 0 1\n", TrajectoryFormat::kTum, ":2:", "before the previous"},
      {"tumq0.txt", "1 1 2 3 0 0 0 0\n", TrajectoryFormat::kTum, ":1:", "zero length"},
      {"eu.csv", "#h\n1,0,0,0,1,0,0,0\n2,0,,0,1,0,0,0\n", TrajectoryFormat::kEuroc, ":3:", "empty"},
      {"eu7.csv", "1,0,0,0,1,0,0\n", TrajectoryFormat::kEuroc, ":1:", "found 7"},
      {"empty.txt", "# only a comment\n\n", TrajectoryFormat::kKitti, ":", "no poses"},
  };
  for (const auto& c : cases) {
    std::string p = write_text(c.name, c.text);
    std::string msg = error_of([&] { read_trajectory(p, c.fmt); });
    EXPECT_NE((msg + ":").find(p + c.where), std::string::npos) << c.name << ": " << msg;
    EXPECT_NE(msg.find(c.what), std::string::npos) << c.name << ": " << msg;
    std::remove(p.c_str());
  }
  EXPECT_NE(error_of([] { read_kitti("/nonexistent/x.txt"); }).find("/nonexistent/x.txt"),
            std::string::npos);
}

TEST(TrajectoryIo, WriterRejectsMismatchedTimestamps) {
  Trajectory t;
  t.poses.resize(3, Eigen::Isometry3d::Identity());
  t.timestamps = {0.0, 1.0};
  EXPECT_NE(error_of([&] { write_tum(temp_path("bad.tum"), t); }).find("2 timestamps for 3 poses"),
            std::string::npos);
}
