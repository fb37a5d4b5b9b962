// Regressions from the trajectory-reader fuzzing work (docs/hardening.md): a writer must not
// truncate long numbers into different ones, and a quaternion with huge components is read as
// its rotation, not as the identity.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/runtime/error.h"

using namespace ffvo::postopt;

namespace {

std::string temp_file(const std::string& name, const std::string& text) {
  std::string p = testing::TempDir() + "/traj_hard_" + std::to_string(getpid()) + "_" + name;
  std::ofstream(p) << text;
  return p;
}

}  // namespace

TEST(TrajectoryHardening, LargeTumTimestampSurvivesARoundTrip) {
  // "%.9f" of 1e100 has 111 characters; a 64-byte buffer used to cut it to 1e52.
  Trajectory t = read_tum(temp_file("big.tum", "1e100 0 0 0 0 0 0 1\n2e100 1 2 3 0 0 0 1\n"));
  std::string out = testing::TempDir() + "/traj_hard_" + std::to_string(getpid()) + "_out.tum";
  write_tum(out, t);
  Trajectory u = read_tum(out);
  ASSERT_EQ(u.size(), 2u);
  EXPECT_DOUBLE_EQ(u.timestamps[0], 1e100);
  EXPECT_DOUBLE_EQ(u.timestamps[1], 2e100);
}

TEST(TrajectoryHardening, LargeEurocTimestampSurvivesARoundTrip) {
  Trajectory t = read_euroc(temp_file("big.csv", "1e80,0,0,0,1,0,0,0\n"));
  std::string out = testing::TempDir() + "/traj_hard_" + std::to_string(getpid()) + "_out.csv";
  write_euroc(out, t);
  EXPECT_DOUBLE_EQ(read_euroc(out).timestamps[0], 1e71);
}

TEST(TrajectoryHardening, EurocWriterRefusesStampsBeyondNanosecondRange) {
  Trajectory t = read_tum(temp_file("huge.tum", "1e300 0 0 0 0 0 0 1\n"));
  std::string out = testing::TempDir() + "/traj_hard_" + std::to_string(getpid()) + "_huge.csv";
  try {
    write_euroc(out, t);
    FAIL() << "no error";
  } catch (const ffvo::Error& e) {
    EXPECT_NE(std::string(e.what()).find(out), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("too large"), std::string::npos) << e.what();
  }
  EXPECT_NE(access(out.c_str(), F_OK), 0) << "no output file may be left behind";
}

TEST(TrajectoryHardening, HugeQuaternionComponentsAreNormalisedNotZeroed) {
  // qx = qw = 1e200: a 90-degree rotation about x. The plain norm overflows to inf and the
  // quaternion became zero, i.e. the identity.
  Trajectory t = read_tum(temp_file("q.tum", "0 0 0 0 1e200 0 0 1e200\n"));
  Eigen::Matrix3d r = t.poses[0].linear();
  EXPECT_NEAR(r(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(r(1, 1), 0.0, 1e-12);
  EXPECT_NEAR(r(2, 1), 1.0, 1e-12);
  EXPECT_NEAR(r(1, 2), -1.0, 1e-12);
}
