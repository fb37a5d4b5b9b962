// ffvo simulate: simulated per-chunk network outputs along a KITTI ground-truth
// trajectory (postopt/kitti_sim.h), written as a chunk folder; with --run, also the back end
// (loops re-run through the simulator, stored as loop chunks) and its evaluation against the
// ground truth, with and without loop closure, and with injected false loops.
#include <chrono>
#include <cstdio>
#include <random>

#include "args.h"
#include "command.h"
#include "ffvo/postopt/chunk_schedule.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/kitti_sim.h"
#include "ffvo/postopt/metrics.h"
#include "ffvo/postopt/post_optimizer.h"
#include "ffvo/postopt/trajectory_plot.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"
#include "ffvo/postopt/postopt_config.h"

namespace ffvo::cli {
namespace {

using namespace ffvo::postopt;

int cmd_simulate(int argc, char** argv) {
  Args a("ffvo simulate --gt POSES.txt --out DIR [options]\n"
         "Simulates per-chunk network outputs (each chunk in its own random Sim(3) gauge, pose noise,\n"
         "scale drift, noisy point maps; see docs/long_horizon.md) along a KITTI trajectory and writes\n"
         "them as a chunk folder for `ffvo postopt DIR`. --run also runs and evaluates the back end.");
  a.option("gt", "", "KITTI ground-truth poses")
      .option("out", "", "chunk folder to write")
      .option("chunk-size", "120", "frames per chunk")
      .option("overlap", "60", "frames shared by consecutive chunks")
      .option("seed", "1", "random seed")
      .option("width", "32", "point-map width")
      .option("height", "10", "point-map height")
      .option("scale-ramp", "0.02", "std of the per-chunk scale change across a chunk")
      .option("yaw-rate", "0.01", "std of the per-chunk yaw bias, deg/frame")
      .option("log-scale-walk", "0", "std per frame of a drive-long random walk of log-scale (noise the back end does not assume)")
      .option("rot-drift", "0", "std per frame of a correlated drive-long angular rate, deg")
      .option("bad-scale-chunk", "-1", "this chunk's point maps 2x too far, its poses not")
      .option("drop-overlap-chunk", "-1", "this chunk lacks every other frame of its overlap with the previous one")
      .option("false-loops", "0", "with --run: inject this fraction of false loop candidates (e.g. 0.05)")
      .flag("run", "run the back end on the simulated chunks and evaluate it")
      .option("plot", "", "with --run: PNG of ground truth, odometry and optimized trajectories")
      .option("json", "", "with --run: write the evaluation here");
  for (const FlagSpec& f : postopt_flags()) {
    if (*f.def) a.option(f.name, f.def, f.help);
    else a.flag(f.name, f.help);
  }
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (!a.has("gt") || !a.has("out")) {
    std::fprintf(stderr, "%s", a.help_text().c_str());
    return kExitUsage;
  }
  Trajectory gt = read_kitti(a.str("gt"));
  SimNoise nz;
  nz.width = a.i("width");
  nz.height = a.i("height");
  nz.scale_ramp = a.f("scale-ramp");
  nz.yaw_rate_deg = a.f("yaw-rate");
  nz.log_scale_walk = a.f("log-scale-walk");
  nz.rot_drift_deg = a.f("rot-drift");
  nz.bad_scale_chunk = a.i("bad-scale-chunk");
  if (!(nz.log_scale_walk >= 0 && nz.log_scale_walk < 1)) throw Error("--log-scale-walk must be in [0, 1)");
  if (!(nz.rot_drift_deg >= 0 && nz.rot_drift_deg < 10)) throw Error("--rot-drift must be in [0, 10) degrees");
  const int64_t drop_chunk = a.i("drop-overlap-chunk");
  const uint64_t seed = uint64_t(a.i("seed"));
  KittiChunkSimulator sim(gt, nz, seed);
  ChunkRunInfo info;
  info.n_frames = int64_t(gt.size());
  info.chunk_size = a.i("chunk-size");
  info.overlap = a.i("overlap");
  info.source = a.str("gt");
  info.model = "simulated (seed " + a.str("seed") + ")";
  const std::string dir = a.str("out");
  ChunkStore store = ChunkStore::create(dir, info);
  auto t0 = std::chrono::steady_clock::now();
  std::vector<FrameRange> ranges = chunk_ranges(info.n_frames, info.chunk_size, info.overlap);
  if (drop_chunk == 0 || drop_chunk >= int64_t(ranges.size()) || nz.bad_scale_chunk >= int64_t(ranges.size()))
    throw Error("--drop-overlap-chunk / --bad-scale-chunk: chunk out of range 1.." + std::to_string(ranges.size() - 1));
  for (size_t k = 0; k < ranges.size(); ++k) {
    ChunkData c = sim.sequential_chunk(int64_t(k), ranges[k].begin, ranges[k].end);
    if (int64_t(k) == drop_chunk) {  // every other frame of the overlap with chunk k-1
      std::vector<int64_t> drop;
      for (int64_t f = ranges[k].begin; f < ranges[k - 1].end; f += 2) drop.push_back(f);
      c = without_frames(c, drop);
    }
    store.put(c, PointStorage::kF16);
  }
  double t_sim = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("simulated %zu chunks of %d frames (overlap %d) for %zu frames in %.1f s -> %s\n", ranges.size(),
              info.chunk_size, info.overlap, gt.size(), t_sim, dir.c_str());
  if (!a.has("run")) return kExitOk;

  // Loop re-runs: simulated, and stored so that `ffvo postopt DIR` can repeat the run alone.
  int64_t next_loop = 0;
  LoopRunner runner = [&](const std::vector<int64_t>& frames) -> std::optional<ChunkData> {
    ChunkData L = sim.loop_chunk(next_loop++, frames);
    store.put(L, PointStorage::kF16);
    return L;
  };
  // False loops: random pairs of frames far apart in time and truly not co-visible.
  std::vector<LoopCandidate> injected;
  PostoptOptions opt = postopt_options_from([&](const std::string& n) {
    for (const FlagSpec& f : postopt_flags())
      if (n == f.name && !*f.def) return std::string(a.has(n) ? "1" : "");
    return a.str(n);
  });
  auto run_once = [&](bool loops, const std::vector<LoopCandidate>& extra, PostoptReport* rep) {
    PostoptOptions o = opt;
    o.loops = loops;
    PostOptimizer po(o, [&](int64_t id) { return store.read(ChunkKind::kSequential, id); }, runner);
    for (const ChunkEntry* e : store.entries_of(ChunkKind::kSequential)) po.add_chunk(store.read(*e));
    po.add_loop_candidates(extra);
    *rep = po.finish();
    return po.frame_poses();
  };
  PostoptReport rep_odo, rep_loop;
  auto t1 = std::chrono::steady_clock::now();
  Trajectory odo = run_once(false, {}, &rep_odo);
  Trajectory opt_traj = run_once(true, {}, &rep_loop);
  double t_run = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  size_t n_true_loops = 0;
  for (const auto& l : rep_loop.loops) n_true_loops += l.verdict == "accepted";
  const double frac = a.f("false-loops");
  PostoptReport rep_false;
  Trajectory false_traj;
  size_t false_rejected = 0, n_injected = 0;
  if (frac > 0) {
    std::mt19937_64 rng(seed * 31 + 7);
    size_t want = std::max<size_t>(1, size_t(std::lround(frac * double(std::max<size_t>(rep_loop.loops.size(), 20)))));
    std::uniform_int_distribution<int64_t> U(0, int64_t(gt.size()) - 1);
    while (injected.size() < want) {
      int64_t i = U(rng), j = U(rng);
      if (i < j) std::swap(i, j);
      if (i - j < 2 * info.chunk_size || sim.covisible(i, j)) continue;
      injected.push_back({i, j, 0.99});
    }
    false_traj = run_once(true, injected, &rep_false);
    for (const auto& l : rep_false.loops)
      if (l.injected) {
        ++n_injected;
        false_rejected += l.verdict != "accepted";
      }
  }
  write_postopt_outputs(dir + "/postopt", opt_traj, rep_loop, nullptr);  // (chunk transforms: ffvo postopt)
  Json out = Json::object();
  auto ate = [&](const Trajectory& t) {
    Trajectory al = apply_alignment(t, alignment_transform(t, gt, Alignment::kSim3));
    return error_stats(ape_errors(gt, al, PoseRelation::kTranslation)).rmse;
  };
  const double L = path_length(gt), ate_odo = ate(odo), ate_opt = ate(opt_traj);
  out["gt"] = a.str("gt");
  out["frames"] = (unsigned long long)gt.size();
  out["chunks"] = (unsigned long long)ranges.size();
  out["path_length_m"] = L;
  out["ate_no_loops_m"] = ate_odo;
  out["ate_no_loops_percent"] = 100 * ate_odo / L;
  out["ate_loops_m"] = ate_opt;
  out["ate_loops_percent"] = 100 * ate_opt / L;
  out["ate_reduction"] = 1 - ate_opt / ate_odo;
  out["loops_accepted"] = (unsigned long long)n_true_loops;
  out["loop_candidates"] = (unsigned long long)rep_loop.loops.size();
  out["seconds_postopt_both_runs"] = t_run;
  out["report"] = rep_loop.to_json();
  // How the chunk alignments respond to the noise: their inlier shares.
  double in_min = 1, in_sum = 0;
  for (const auto& r : rep_loop.sequential) {
    in_min = std::min(in_min, r.inlier_fraction);
    in_sum += r.inlier_fraction;
  }
  out["inlier_fraction_mean"] = rep_loop.sequential.empty() ? 1.0 : in_sum / double(rep_loop.sequential.size());
  out["inlier_fraction_min"] = in_min;
  Json bad = Json::array();
  for (const auto& b : rep_loop.bad_chunks) {
    bad.push_back((long long)b.id);
    std::fprintf(stderr, "simulate: bad chunk %lld: %s\n", (long long)b.id, b.reason.c_str());
  }
  out["bad_chunks"] = bad;
  std::printf("path %.1f m | ATE (Sim3-aligned) without loops %.3f m (%.3f %%), with loops %.3f m (%.3f %%): %.1f %% lower | "
              "%zu loops accepted of %zu candidates\n",
              L, ate_odo, 100 * ate_odo / L, ate_opt, 100 * ate_opt / L, 100 * (1 - ate_opt / ate_odo), n_true_loops,
              rep_loop.loops.size());
  if (frac > 0) {
    double ate_f = ate(false_traj);
    out["false_loops_injected"] = (unsigned long long)n_injected;
    out["false_loops_rejected"] = (unsigned long long)false_rejected;
    out["ate_with_false_loops_m"] = ate_f;
    out["report_with_false_loops"] = rep_false.to_json();
    std::printf("false loops: %zu injected, %zu rejected; ATE with them %.3f m\n", n_injected, false_rejected, ate_f);
  }
  if (a.has("json")) write_file_atomic(a.str("json"), out.dump(2) + "\n");
  if (a.has("plot")) {
    write_postopt_plot(a.str("plot"), gt, odo, opt_traj);
  }
  return kExitOk;
}

}  // namespace

FFVO_COMMAND(simulate, "simulated chunk outputs along a KITTI trajectory (back-end validation)", cmd_simulate);

}  // namespace ffvo::cli
