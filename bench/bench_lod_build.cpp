// LOD build at the scale of issue 19: a synthetic street along a 50 km drive (the KITTI 00
// ground truth, 3.7 km, scaled up to one connected 50 km path) streamed slice by slice into a
// LodBuilder, as a growing fused map would be, then finish(). Prints points, build times
// (synthesis, ingest, finish), disk size, nodes, levels and peak RSS, and writes the LOD folder
// and the scaled trajectory (KITTI poses) so the renders can draw it.
//
//   bench_lod_build --points 200000000 --out /tmp/lod200m
#include <sys/stat.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ffvo/map/lod_cloud.h"
#include "ffvo/map/lod_octree.h"
#include "ffvo/map/synthetic_cloud.h"
#include "ffvo/runtime/process_stats.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}


struct Pose {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

std::vector<Pose> read_kitti(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ffvo::file_error(path, "cannot open");
  std::vector<Pose> out;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream is(line);
    double v[12];
    for (double& x : v)
      if (!(is >> x)) throw ffvo::file_error(path, "line " + std::to_string(n) + ": not 12 numbers");
    Pose p;
    p.R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    p.t << v[3], v[7], v[11];
    out.push_back(p);
  }
  if (out.size() < 2) throw ffvo::file_error(path, "fewer than two poses");
  return out;
}

const char* arg(int argc, char** argv, const char* name, const char* def) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return def;
}

}  // namespace

int main(int argc, char** argv) try {
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--help")) {
      std::printf(
          "usage: bench_lod_build [--points N] [--out DIR] [--traj-out FILE] [--gt KITTI.txt] [--km K]\n"
          "       [--slice-points N] [--grid N] [--leaf-points N] [--memory-points N] [--temp-dir DIR]\n");
      return 0;
    }
  const uint64_t n_points = std::strtoull(arg(argc, argv, "--points", "200000000"), nullptr, 10);
  const std::string out = arg(argc, argv, "--out", "/tmp/lod_bench");
  const std::string traj_out = arg(argc, argv, "--traj-out", (out + ".poses_kitti.txt").c_str());
  const std::string gt = arg(argc, argv, "--gt",
                             FFVO_SHARED_DIR "/data/kitti_odom_eval/dataset/kitti_odom/gt_poses/00.txt");
  const double km = std::atof(arg(argc, argv, "--km", "50"));
  const uint64_t slice_points = std::strtoull(arg(argc, argv, "--slice-points", "4000000"), nullptr, 10);
  ffvo::map::LodBuildOptions opt;
  opt.grid = uint32_t(std::atoi(arg(argc, argv, "--grid", "128")));
  opt.leaf_points = uint32_t(std::atoi(arg(argc, argv, "--leaf-points", "50000")));
  opt.memory_points = std::strtoull(arg(argc, argv, "--memory-points", "4000000"), nullptr, 10);
  opt.temp_dir = arg(argc, argv, "--temp-dir", "");
  if (n_points == 0 || slice_points == 0 || !(km > 0)) throw ffvo::Error("--points, --slice-points and --km must be positive");

  // The drive: KITTI 00 scaled so its path is `km` long; up = minus the cameras' mean y axis.
  std::vector<Pose> poses = read_kitti(gt);
  double length = 0;
  for (size_t i = 1; i < poses.size(); ++i) length += (poses[i].t - poses[i - 1].t).norm();
  const double scale = km * 1000.0 / length;
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (Pose& p : poses) {
    p.t *= scale;
    up -= p.R.col(1);
  }
  up.normalize();
  {
    std::string s;
    char buf[512];
    for (const Pose& p : poses) {
      std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", p.R(0, 0),
                    p.R(0, 1), p.R(0, 2), p.t.x(), p.R(1, 0), p.R(1, 1), p.R(1, 2), p.t.y(), p.R(2, 0), p.R(2, 1),
                    p.R(2, 2), p.t.z());
      s += buf;
    }
    ffvo::write_file_atomic(traj_out, s);
  }
  std::vector<double> cum(poses.size(), 0.0);
  for (size_t i = 1; i < poses.size(); ++i) cum[i] = cum[i - 1] + (poses[i].t - poses[i - 1].t).norm();
  const double total = cum.back();
  auto at = [&](double s) {
    size_t i = size_t(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
    i = std::min(std::max<size_t>(i, 1), poses.size() - 1);
    const double seg = cum[i] - cum[i - 1];
    const double f = seg > 0 ? (s - cum[i - 1]) / seg : 0;
    return std::make_pair(i, Eigen::Vector3d(poses[i - 1].t + (poses[i].t - poses[i - 1].t) * f));
  };

  std::printf("bench_lod_build: %llu points along %.1f km (%s x %.3f, %zu poses), slices of %llu points\n",
              (unsigned long long)n_points, total / 1000.0, gt.c_str(), scale, poses.size(),
              (unsigned long long)slice_points);
  std::printf("options: grid %u, leaf_points %u, memory_points %zu -> %s\n", opt.grid, opt.leaf_points,
              opt.memory_points, out.c_str());
  std::fflush(stdout);

  const double t0 = now_s();
  double synth_s = 0;
  ffvo::map::LodBuilder builder(out, opt);
  const uint64_t slices = (n_points + slice_points - 1) / slice_points;
  uint64_t done = 0;
  for (uint64_t k = 0; k < slices; ++k) {
    // Slice k covers [s0, s1) of the path and gets points in proportion to its length.
    const double s0 = total * double(k) / double(slices), s1 = total * double(k + 1) / double(slices);
    const uint64_t n = (k + 1 == slices) ? n_points - done : n_points / slices;
    std::vector<Eigen::Vector3d> sub;
    auto a = at(s0), b = at(s1);
    sub.push_back(a.second);
    for (size_t i = a.first; i < b.first; ++i) sub.push_back(poses[i].t);
    sub.push_back(b.second);
    const double ts = now_s();
    const ffvo::map::Cloud c = ffvo::map::synthesize_street_cloud(sub, up, size_t(n), 1000 + k);
    synth_s += now_s() - ts;
    ffvo::map::add_cloud(builder, c, "slice " + std::to_string(k));
    done += n;
    if ((k + 1) % 10 == 0 || k + 1 == slices) {
      std::printf("  %llu / %llu points in (%.0f s)\n", (unsigned long long)done, (unsigned long long)n_points,
                  now_s() - t0);
      std::fflush(stdout);
    }
  }
  const double t_ingested = now_s();
  const ffvo::map::LodBuildStats st = builder.finish();
  const double t_end = now_s();
  struct stat sb;
  ffvo::map::LodOctree check(out);  // opens and verifies the hierarchy
  std::printf("points      %llu\n", (unsigned long long)st.points);
  std::printf("ingest      %.1f s wall (synthesis %.1f s, builder add %.1f s)\n", t_ingested - t0, synth_s, st.ingest_s);
  std::printf("finish      %.1f s\n", t_end - t_ingested);
  std::printf("disk        %.2f GiB (%.2f bytes/point)\n", double(st.bytes) / double(1ull << 30),
              double(st.bytes) / double(st.points));
  std::printf("nodes       %llu, levels %u, root %u points\n", (unsigned long long)st.nodes, st.levels,
              check.nodes()[0].count);
  std::printf("peak RSS    %.0f MiB (builder's points in memory at most %zu)\n", ffvo::peak_rss_mib(),
              st.peak_points_in_memory);
  std::printf("trajectory  %s (%s)\n", traj_out.c_str(), ::stat(traj_out.c_str(), &sb) == 0 ? "written" : "missing");
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_lod_build: error: %s\n", e.what());
  return 1;
}
