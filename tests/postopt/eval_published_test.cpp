// ffvo's metrics against outputs that other tools published for the same inputs (shared/data):
//  - evo's saved results (KITTI 00, ORB-SLAM2 and S-PTAM: APE with SE(3) Umeyama, RPE for
//    delta = 10 m consecutive pairs): every statistic and every element of the error array;
//  - the KITTI devkit's outputs for the ORB-SLAM2 runs (sequences 00-10 renamed 11-21):
//    errors/NN.txt, plot_error/NN_{tl,rl,ts,rs}.txt, avg_*, stats.txt - byte for byte;
//  - kitti-odom-eval's example_0 (7dof), the values its README screenshot prints;
//  - evo's saved rpe-for-each results (topics of evo's ROS_example.bag, extracted to TUM files in
//    tests/data/postopt/evo_bag/): timestamp association, then for each path length the mean
//    RPE over all reference pairs of that length (evo --all_pairs --pairs_from_reference).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "ffvo/postopt/kitti_drift.h"
#include "ffvo/postopt/kitti_odom_eval.h"
#include "ffvo/postopt/metrics.h"
#include "ffvo/runtime/json.h"
#include "../common/shared_data.h"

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

// The issue asks for 1e-6; evo's results are matched far closer than that, so the evo checks ask
// for 1e-9 (the float32 devkit-style tools keep 1e-6).
void expect_rel(double got, double want, const std::string& what, double rel = 1e-6) {
  EXPECT_LE(std::abs(got - want), rel * std::abs(want) + 1e-15) << what << ": got " << got << " want " << want;
}
constexpr double kEvoRel = 1e-9;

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
  expect_rel(s.rmse, stats.get_number("rmse"), zip_name + " rmse", kEvoRel);
  expect_rel(s.mean, stats.get_number("mean"), zip_name + " mean", kEvoRel);
  expect_rel(s.median, stats.get_number("median"), zip_name + " median", kEvoRel);
  expect_rel(s.std, stats.get_number("std"), zip_name + " std", kEvoRel);
  expect_rel(s.min, stats.get_number("min"), zip_name + " min", kEvoRel);
  expect_rel(s.max, stats.get_number("max"), zip_name + " max", kEvoRel);
  expect_rel(s.sse, stats.get_number("sse"), zip_name + " sse", kEvoRel);
  std::vector<double> want = read_npy_f64(dir + "/error_array.npz");
  ASSERT_EQ(errors.size(), want.size()) << zip_name;
  for (size_t i = 0; i < want.size(); ++i) expect_rel(errors[i], want[i], zip_name + " error " + std::to_string(i), kEvoRel);
}

}  // namespace

TEST(EvalPublished, EvoApeKitti00OrbAndSptam) {
  FFVO_REQUIRE_SHARED("data");
  Trajectory gt = read_kitti(kEvo + "KITTI_00_gt.txt");
  for (auto [est_file, zip] : {std::pair{"KITTI_00_ORB.txt", "orb_ape"}, {"KITTI_00_SPTAM.txt", "sptam_ape"}}) {
    Trajectory est = read_kitti(kEvo + est_file);
    Trajectory aligned = apply_alignment(est, alignment_transform(est, gt, Alignment::kSE3));
    check_evo_result(zip, ape_errors(gt, aligned, PoseRelation::kTranslation));
  }
}

TEST(EvalPublished, EvoRpe10mConsecutiveKitti00) {
  FFVO_REQUIRE_SHARED("data");
  Trajectory gt = read_kitti(kEvo + "KITTI_00_gt.txt");
  for (auto [est_file, zip] : {std::pair{"KITTI_00_ORB.txt", "orb_rpe"}, {"KITTI_00_SPTAM.txt", "sptam_rpe"}}) {
    Trajectory est = read_kitti(kEvo + est_file);
    IdPairs pairs = rpe_pairs(est, 10.0, DeltaUnit::kMeters, false);
    check_evo_result(zip, rpe_errors(gt, est, pairs, PoseRelation::kTranslation));
  }
}

// evo 2018's evo_rpe-for-each (demo test/demos/rpe-for-each_demo.sh: `evo_rpe-for-each bag
// ROS_example.bag groundtruth ORB-SLAM --mode path --bins 10 20 30 40 50 --tols 0.1 ...`): the
// topics are associated by bag record time (max diff 0.01 s), the pairs of each bin come from the
// REFERENCE (all pairs whose path length is within tol * bin of the bin), not aligned, and the
// saved number is the mean translation RPE. The zip holds the bins (seconds_from_start.npz), the
// means (error_array.npz) and stats.json {bin: mean}; info.json names the estimate topic.
TEST(EvalPublished, EvoRpeForEachRosExampleBag) {
  FFVO_REQUIRE_SHARED("data");
  const std::string bag = std::string(FFVO_TEST_DATA) + "/postopt/evo_bag/";
  Trajectory gt_all = read_tum(bag + "groundtruth.tum");
  for (auto [topic, zip] : {std::pair{"ORB-SLAM", "orb_rpe-for-each"}, {"S-PTAM", "sptam_rpe-for-each"}}) {
    std::string dir = unzip_result(zip);
    ffvo::Json info = ffvo::Json::parse(slurp(dir + "/info.json"), zip);
    EXPECT_EQ(info.at("est_name").as_string(), topic) << zip;
    EXPECT_EQ(info.at("ref_name").as_string(), "groundtruth") << zip;
    EXPECT_NE(info.at("title").as_string().find("translation part"), std::string::npos) << zip;
    EXPECT_NE(info.at("title").as_string().find("(not aligned)"), std::string::npos) << zip;
    ffvo::Json stats = ffvo::Json::parse(slurp(dir + "/stats.json"), zip);
    std::vector<double> bins = read_npy_f64(dir + "/seconds_from_start.npz");
    std::vector<double> want = read_npy_f64(dir + "/error_array.npz");
    ASSERT_EQ(bins.size(), want.size()) << zip;
    ASSERT_EQ(bins.size(), 5u) << zip;

    auto [gt, est] = associate_by_time(gt_all, read_tum(bag + topic + ".tum"), 0.01, 0.0);
    for (size_t k = 0; k < bins.size(); ++k) {
      IdPairs pairs = rpe_pairs(gt, bins[k], DeltaUnit::kMeters, /*all_pairs=*/true, /*rel_tol=*/0.1);
      ErrorStats s = error_stats(rpe_errors(gt, est, pairs, PoseRelation::kTranslation));
      char key[32];
      std::snprintf(key, sizeof key, "%.1f", bins[k]);  // Python's str(10.0)
      expect_rel(s.mean, want[k], std::string(zip) + " mean at " + key + " m", kEvoRel);
      expect_rel(s.mean, stats.get_number(key), std::string(zip) + " stats.json " + key, kEvoRel);
    }
  }
}

TEST(EvalPublished, KittiDevkitOrbSlam2ByteForByte) {
  FFVO_REQUIRE_SHARED("data");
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
  FFVO_REQUIRE_SHARED("data");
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
