// ffvo's metrics against outputs that other tools published for the same inputs (shared/data):
//  - evo's saved results (KITTI 00, ORB-SLAM2 and S-PTAM: APE with SE(3) Umeyama, RPE for
//    delta = 10 m consecutive pairs): every statistic and every element of the error array;
//  - the KITTI devkit's outputs for the ORB-SLAM2 runs (sequences 00-10 renamed 11-21):
//    errors/NN.txt, plot_error/NN_{tl,rl,ts,rs}.txt, avg_*, stats.txt - byte for byte;
//  - kitti-odom-eval's example_0 (7dof), the values its README screenshot prints.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "ffvo/postopt/kitti_drift.h"
#include "ffvo/postopt/kitti_odom_eval.h"
#include "ffvo/postopt/metrics.h"
#include "ffvo/runtime/json.h"

using namespace ffvo::postopt;

namespace {

const std::string kShared = FFVO_SHARED_DIR;
const std::string kEvo = kShared + "/data/evo_test_data/test/data/";
const std::string kDevkit = kShared + "/data/kitti_devkit_orbslam2_turtlezhong/devkit/cpp/";

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  EXPECT_TRUE(bool(in)) << "cannot open " << p;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void expect_rel(double got, double want, const std::string& what) {
  EXPECT_LE(std::abs(got - want), 1e-6 * std::abs(want) + 1e-15) << what << ": got " << got << " want " << want;
}

// evo's .zip results: unpacked with the system's unzip into a fresh folder.
std::string unzip_result(const std::string& name) {
  std::string dir = testing::TempDir() + "/evo_res_" + std::to_string(getpid()) + "_" + name;
  std::string cmd = "rm -rf '" + dir + "' && mkdir -p '" + dir + "' && unzip -q -o '" + kEvo +
                    "res_files/" + name + ".zip' -d '" + dir + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return dir;
}

// A 1-D float64 .npy array (evo stores error_array.npz as plain .npy).
std::vector<double> read_npy_f64(const std::string& path) {
  std::string s = slurp(path);
  EXPECT_GE(s.size(), 10u);
  EXPECT_EQ(s.substr(1, 5), "NUMPY");
  size_t hlen = s[6] == 1 ? size_t(uint8_t(s[8])) | size_t(uint8_t(s[9])) << 8 : 0;
  size_t off = 10 + hlen;
  std::string header = s.substr(10, hlen);
  EXPECT_NE(header.find("<f8"), std::string::npos) << header;
  std::vector<double> v((s.size() - off) / 8);
  std::memcpy(v.data(), s.data() + off, v.size() * 8);
  return v;
}

void check_evo_result(const std::string& zip_name, const std::vector<double>& errors) {
  std::string dir = unzip_result(zip_name);
  ffvo::Json stats = ffvo::Json::parse(slurp(dir + "/stats.json"), zip_name);
  ErrorStats s = error_stats(errors);
  expect_rel(s.rmse, stats.get_number("rmse"), zip_name + " rmse");
  expect_rel(s.mean, stats.get_number("mean"), zip_name + " mean");
  expect_rel(s.median, stats.get_number("median"), zip_name + " median");
  expect_rel(s.std, stats.get_number("std"), zip_name + " std");
  expect_rel(s.min, stats.get_number("min"), zip_name + " min");
  expect_rel(s.max, stats.get_number("max"), zip_name + " max");
  expect_rel(s.sse, stats.get_number("sse"), zip_name + " sse");
  std::vector<double> want = read_npy_f64(dir + "/error_array.npz");
  ASSERT_EQ(errors.size(), want.size()) << zip_name;
  for (size_t i = 0; i < want.size(); ++i) expect_rel(errors[i], want[i], zip_name + " error " + std::to_string(i));
}

}  // namespace

TEST(EvalPublished, EvoApeKitti00OrbAndSptam) {
  Trajectory gt = read_kitti(kEvo + "KITTI_00_gt.txt");
  for (auto [est_file, zip] : {std::pair{"KITTI_00_ORB.txt", "orb_ape"}, {"KITTI_00_SPTAM.txt", "sptam_ape"}}) {
    Trajectory est = read_kitti(kEvo + est_file);
    Trajectory aligned = apply_alignment(est, alignment_transform(est, gt, Alignment::kSE3));
    check_evo_result(zip, ape_errors(gt, aligned, PoseRelation::kTranslation));
  }
}

TEST(EvalPublished, EvoRpe10mConsecutiveKitti00) {
  Trajectory gt = read_kitti(kEvo + "KITTI_00_gt.txt");
  for (auto [est_file, zip] : {std::pair{"KITTI_00_ORB.txt", "orb_rpe"}, {"KITTI_00_SPTAM.txt", "sptam_rpe"}}) {
    Trajectory est = read_kitti(kEvo + est_file);
    IdPairs pairs = rpe_pairs(est, 10.0, DeltaUnit::kMeters, false);
    check_evo_result(zip, rpe_errors(gt, est, pairs, PoseRelation::kTranslation));
  }
}

TEST(EvalPublished, KittiDevkitOrbSlam2ByteForByte) {
  std::vector<KittiSegment> all;
  for (int seq = 11; seq <= 21; ++seq) {
    std::string nn = std::to_string(seq);
    Trajectory gt = read_kitti(kDevkit + "data/odometry/poses/" + nn + ".txt");
    Trajectory est = read_kitti(kDevkit + "results/ORB/data/" + nn + ".txt");
    std::vector<KittiSegment> seg = kitti_segment_errors(gt, est);
    EXPECT_EQ(format_segments(seg), slurp(kDevkit + "results/ORB/errors/" + nn + ".txt")) << nn;
    const std::string pe = kDevkit + "results/ORB/plot_error/" + nn;
    EXPECT_EQ(format_per_length(seg, 't'), slurp(pe + "_tl.txt")) << nn;
    EXPECT_EQ(format_per_length(seg, 'r'), slurp(pe + "_rl.txt")) << nn;
    EXPECT_EQ(format_per_speed(seg, 't'), slurp(pe + "_ts.txt")) << nn;
    EXPECT_EQ(format_per_speed(seg, 'r'), slurp(pe + "_rs.txt")) << nn;
    all.insert(all.end(), seg.begin(), seg.end());
  }
  const std::string avg = kDevkit + "results/ORB/plot_error/avg";
  EXPECT_EQ(format_per_length(all, 't'), slurp(avg + "_tl.txt"));
  EXPECT_EQ(format_per_length(all, 'r'), slurp(avg + "_rl.txt"));
  EXPECT_EQ(format_per_speed(all, 't'), slurp(avg + "_ts.txt"));
  EXPECT_EQ(format_per_speed(all, 'r'), slurp(avg + "_rs.txt"));
  EXPECT_EQ(format_stats(all), slurp(kDevkit + "results/ORB/stats.txt"));
}

TEST(EvalPublished, KittiOdomEvalExample0) {
  ffvo::Json want = ffvo::Json::parse(slurp(std::string(FFVO_TEST_DATA) + "/postopt/kitti_odom_eval_example_0.json"));
  const std::string root = kShared + "/data/kitti_odom_eval/";
  for (const auto& [seq, w] : want.at("sequences").as_object()) {
    OdomEvalResult r = kitti_odom_eval(read_kitti_indexed(root + "dataset/kitti_odom/gt_poses/" + seq + ".txt"),
                                       read_kitti_indexed(root + "result/example_0/" + seq + ".txt"),
                                       OdomEvalAlign::k7Dof);
    expect_rel(r.t_err_percent(), w.get_number("t_err_percent"), seq + " t_err");
    expect_rel(r.r_err_deg_per_100m(), w.get_number("r_err_deg_per_100m"), seq + " r_err");
    expect_rel(r.ate, w.get_number("ate"), seq + " ate");
    expect_rel(r.rpe_trans, w.get_number("rpe_m"), seq + " rpe m");
    expect_rel(r.rpe_rot_deg(), w.get_number("rpe_deg"), seq + " rpe deg");
  }
}
