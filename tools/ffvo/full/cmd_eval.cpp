// ffvo eval: trajectory accuracy as evo and the KITTI devkit report it (docs/eval.md).
#include <cstdio>
#include <sstream>

#include "args.h"
#include "command.h"
#include "ffvo/postopt/kitti_drift.h"
#include "ffvo/postopt/kitti_odom_eval.h"
#include "ffvo/postopt/metrics.h"
#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/postopt/trajectory_plot.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

namespace ffvo::cli {
namespace {

using namespace ffvo::postopt;

std::vector<double> parse_list(const std::string& s, const std::string& flag) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    char* end = nullptr;
    double x = std::strtod(tok.c_str(), &end);
    if (tok.empty() || end != tok.c_str() + tok.size() || !(x > 0))
      throw Error("--" + flag + ": '" + tok + "' is not a positive number");
    v.push_back(x);
  }
  return v;
}

TrajectoryFormat format_of(const std::string& flag, const std::string& path) {
  return flag == "auto" ? guess_trajectory_format(path) : parse_trajectory_format(flag);
}

int run_odom_eval(const Args& a, const std::string& gt_path, const std::string& est_path) {
  OdomEvalResult r = kitti_odom_eval(read_kitti_indexed(gt_path), read_kitti_indexed(est_path),
                                     parse_odom_eval_align(a.str("odom-eval-align")));
  std::printf("protocol: kitti-odom-eval (align %s)\n", a.str("odom-eval-align").c_str());
  std::printf("Translational error (%%):     %.15g\n", r.t_err_percent());
  std::printf("Rotational error (deg/100m): %.15g\n", r.r_err_deg_per_100m());
  std::printf("ATE (m):   %.15g\nRPE (m):   %.15g\nRPE (deg): %.15g\n", r.ate, r.rpe_trans, r.rpe_rot_deg());
  if (a.has("json")) {
    Json j = Json::object();
    j["protocol"] = "kitti-odom-eval";
    j["reference"] = gt_path;
    j["estimate"] = est_path;
    j["align"] = a.str("odom-eval-align");
    j["t_err_percent"] = r.t_err_percent();
    j["r_err_deg_per_100m"] = r.r_err_deg_per_100m();
    j["n_segments"] = (unsigned long long)r.n_segments;
    j["ate_m"] = r.ate;
    j["rpe_m"] = r.rpe_trans;
    j["rpe_deg"] = r.rpe_rot_deg();
    write_file_atomic(a.str("json"), j.dump(2) + "\n");
  }
  return kExitOk;
}

int cmd_eval(int argc, char** argv) {
  Args a("ffvo eval REFERENCE ESTIMATE [options]\n"
         "Compares an estimated trajectory with ground truth: APE (ATE) after Umeyama alignment,\n"
         "RPE, and for KITTI files the devkit's drift. Matches evo and the KITTI devkit.\n"
         "evo 2018's rpe-for-each (mean RPE per path length, e.g. 10..50 m):\n"
         "  --align none --rpe-unit m --rpe-delta 10,20,30,40,50 --all-pairs --pairs-from-reference");
  a.option("format", "auto", "both files: auto | kitti | tum | euroc")
      .option("ref-format", "", "reference format (overrides --format)")
      .option("est-format", "", "estimate format (overrides --format)")
      .option("align", "sim3", "none | se3 | sim3 | scale (evo -a / -as / -s)")
      .option("align-first", "0", "align on the first N poses only (0: all)")
      .option("t-max-diff", "0.01", "max timestamp difference for association, s (evo)")
      .option("t-offset", "0", "time offset added to the estimate's stamps, s")
      .option("rpe-delta", "1", "RPE deltas, comma-separated")
      .option("rpe-unit", "frames", "frames | m")
      .flag("all-pairs", "RPE over all pairs instead of consecutive ones")
      .option("rpe-tol", "0.1", "all pairs in m: keep a pair within this fraction of delta (evo --delta_tol)")
      .flag("pairs-from-reference", "choose RPE pairs on the reference, not the estimate (evo --pairs_from_reference)")
      .option("pose-relation", "trans", "APE/RPE error: trans | angle_deg | angle_rad | full | rot_part")
      .flag("no-kitti", "skip the KITTI drift metric")
      .option("devkit-dir", "", "also write the devkit's errors/plot_error/stats files here")
      .option("json", "", "write all numbers to this JSON file")
      .option("plot", "", "write a top-down PNG of estimate vs reference")
      .option("plot-plane", "auto", "auto | xy | xz | yz")
      .option("protocol", "evo", "evo | kitti-odom-eval")
      .option("odom-eval-align", "7dof", "kitti-odom-eval alignment: none|scale|scale_7dof|7dof|6dof");
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().size() != 2) {
    std::fprintf(stderr, "%s", a.help_text().c_str());
    return kExitUsage;
  }
  const std::string gt_path = a.positional()[0], est_path = a.positional()[1];
  if (a.str("protocol") == "kitti-odom-eval") return run_odom_eval(a, gt_path, est_path);
  if (a.str("protocol") != "evo") throw Error("--protocol: expected evo or kitti-odom-eval");

  std::string rf = a.str("ref-format").empty() ? a.str("format") : a.str("ref-format");
  std::string ef = a.str("est-format").empty() ? a.str("format") : a.str("est-format");
  Trajectory ref = read_trajectory(gt_path, format_of(rf, gt_path));
  Trajectory est = read_trajectory(est_path, format_of(ef, est_path));
  const bool timed = ref.has_timestamps() && est.has_timestamps();
  if (ref.has_timestamps() != est.has_timestamps())
    throw Error("one trajectory has timestamps and the other not (" + gt_path + ", " + est_path +
                "): cannot pair their poses; give both in TUM/EuRoC form or both in KITTI form");
  if (timed) {
    std::pair<Trajectory, Trajectory> pr;
    try {
      pr = associate_by_time(ref, est, a.f("t-max-diff"), a.f("t-offset"));
    } catch (const Error& e) {
      throw Error(gt_path + " vs " + est_path + ": " + e.what());
    }
    ref = pr.first;
    est = pr.second;
  } else if (ref.size() != est.size()) {
    throw Error("reference " + gt_path + " has " + std::to_string(ref.size()) + " poses, estimate " +
                est_path + " has " + std::to_string(est.size()) +
                " (KITTI files carry no timestamps, so the counts must be equal)");
  }

  const Alignment align = parse_alignment(a.str("align"));
  const int n_first = a.i("align-first");
  if (n_first < 0) throw Error("--align-first must be >= 0");
  Sim3 S = alignment_transform(est, ref, align, size_t(n_first));
  Trajectory aligned = apply_alignment(est, S);
  const PoseRelation rel = parse_pose_relation(a.str("pose-relation"));

  Json out = Json::object();
  out["reference"] = gt_path;
  out["estimate"] = est_path;
  out["n_poses"] = (unsigned long long)ref.size();
  Json al = Json::object();
  al["method"] = alignment_name(align);
  al["scale"] = S.s;
  Json rot = Json::array(), tr = Json::array();
  for (int i = 0; i < 3; ++i) {
    Json row = Json::array();
    for (int k = 0; k < 3; ++k) row.push_back(S.R(i, k));
    rot.push_back(row);
    tr.push_back(S.t(i));
  }
  al["rotation"] = rot;
  al["translation"] = tr;
  out["alignment"] = al;
  const double L = path_length(ref);
  out["path_length_m"] = L;

  ErrorStats ape = error_stats(ape_errors(ref, aligned, rel));
  out["ape"] = error_stats_json(ape);
  out["ape"]["pose_relation"] = pose_relation_name(rel);
  std::printf("poses %zu, path %.3f m, alignment %s (scale %.9g)\n", ref.size(), L, alignment_name(align), S.s);
  std::printf("APE (%s): rmse %.9g  mean %.9g  median %.9g  std %.9g  min %.9g  max %.9g\n",
              pose_relation_name(rel), ape.rmse, ape.mean, ape.median, ape.std, ape.min, ape.max);
  if (rel == PoseRelation::kTranslation && L > 0) {
    out["ape_rmse_percent_of_path"] = 100.0 * ape.rmse / L;
    std::printf("ATE rmse = %.4f %% of the path length\n", 100.0 * ape.rmse / L);
  }

  const DeltaUnit unit = a.str("rpe-unit") == "m" ? DeltaUnit::kMeters
                         : a.str("rpe-unit") == "frames" ? DeltaUnit::kFrames
                         : throw Error("--rpe-unit: expected frames or m");
  const double rpe_tol = a.f("rpe-tol");
  if (!(rpe_tol >= 0)) throw Error("--rpe-tol must be >= 0");
  const bool pairs_from_ref = a.has("pairs-from-reference");
  Json rpes = Json::array();
  for (double delta : parse_list(a.str("rpe-delta"), "rpe-delta")) {
    IdPairs pairs = rpe_pairs(pairs_from_ref ? ref : aligned, delta, unit, a.has("all-pairs"), rpe_tol);
    Json r = Json::object();
    r["delta"] = delta;
    r["unit"] = unit == DeltaUnit::kMeters ? "m" : "frames";
    r["all_pairs"] = a.has("all-pairs");
    r["pairs_from"] = pairs_from_ref ? "reference" : "estimate";
    if (a.has("all-pairs") && unit == DeltaUnit::kMeters) r["rel_tol"] = rpe_tol;
    ErrorStats t = error_stats(rpe_errors(ref, aligned, pairs, PoseRelation::kTranslation));
    ErrorStats d = error_stats(rpe_errors(ref, aligned, pairs, PoseRelation::kRotationAngleDeg));
    r["trans_m"] = error_stats_json(t);
    r["rot_deg"] = error_stats_json(d);
    rpes.push_back(r);
    std::printf("RPE delta %g %s (%zu pairs): trans rmse %.9g mean %.9g median %.9g max %.9g m | "
                "rot rmse %.9g mean %.9g median %.9g max %.9g deg\n",
                delta, unit == DeltaUnit::kMeters ? "m" : "frames", t.n, t.rmse, t.mean, t.median, t.max,
                d.rmse, d.mean, d.median, d.max);
  }
  out["rpe"] = rpes;

  // KITTI drift: only meaningful for frame-by-frame 10 Hz sequences long enough for 100 m.
  if (!a.has("no-kitti") && !timed) {
    std::vector<KittiSegment> seg = kitti_segment_errors(ref, aligned);
    if (!seg.empty()) {
      KittiDrift d = kitti_drift(seg);
      Json k = Json::object();
      k["t_err_percent"] = d.t_err_percent();
      k["r_err_deg_per_100m"] = d.r_err_deg_per_100m();
      k["n_segments"] = (unsigned long long)d.n_segments;
      out["kitti"] = k;
      std::printf("KITTI drift: t_err %.6f %%  r_err %.6f deg/100m  (%zu segments)\n", d.t_err_percent(),
                  d.r_err_deg_per_100m(), d.n_segments);
      if (a.has("devkit-dir")) {
        const std::string dir = a.str("devkit-dir");
        make_dirs(dir + "/errors");
        make_dirs(dir + "/plot_error");
        write_file_atomic(dir + "/errors/seq.txt", format_segments(seg));
        write_file_atomic(dir + "/plot_error/seq_tl.txt", format_per_length(seg, 't'));
        write_file_atomic(dir + "/plot_error/seq_rl.txt", format_per_length(seg, 'r'));
        write_file_atomic(dir + "/plot_error/seq_ts.txt", format_per_speed(seg, 't'));
        write_file_atomic(dir + "/plot_error/seq_rs.txt", format_per_speed(seg, 'r'));
        write_file_atomic(dir + "/stats.txt", format_stats(seg));
      }
    } else {
      std::printf("KITTI drift: trajectory shorter than 100 m, no segments\n");
    }
  }
  if (a.has("json")) write_file_atomic(a.str("json"), out.dump(2) + "\n");
  if (a.has("plot")) {
    PlotPlane plane = parse_plot_plane(a.str("plot-plane"));
    std::vector<PlotSeries> series(2);
    series[0].xy = project_top_down(ref, plane, &ref);
    series[0].r = series[0].g = series[0].b = 150;
    series[0].width_px = 4.0;
    series[1].xy = project_top_down(aligned, plane, &ref);
    series[1].r = 30;
    series[1].g = 90;
    series[1].b = 230;
    series[1].width_px = 1.6;
    write_trajectory_plot(a.str("plot"), series);
  }
  return kExitOk;
}

}  // namespace

FFVO_COMMAND(eval, "trajectory accuracy (APE/ATE, RPE, KITTI drift) as evo and the devkit", cmd_eval);

}  // namespace ffvo::cli
