// ffvo postopt DIR: the long-horizon back end re-run alone from a chunk folder (chunk_store.h):
// chunk chain, loop closure from stored loop chunks, Sim(3) pose graph; final poses, per-chunk
// Sim(3) transforms for the fused cloud, a report, and optionally an evaluation against ground truth.
#include <chrono>
#include <cstdio>

#include "args.h"
#include "command.h"
#include "ffvo/pipeline/backend.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/metrics.h"
#include "ffvo/postopt/post_optimizer.h"
#include "ffvo/postopt/postopt_config.h"
#include "ffvo/postopt/trajectory_plot.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

namespace ffvo::cli {
namespace {

using namespace ffvo::postopt;

int cmd_postopt(int argc, char** argv) {
  Args a("ffvo postopt DIR [options]\n"
         "Post-optimization from the chunk folder DIR: aligns each chunk to the previous one as it is\n"
         "read (one chunk in memory at a time), closes loops with the loop chunks stored in DIR,\n"
         "solves the Sim(3) pose graph and writes DIR/postopt/ (or --out): poses_kitti.txt,\n"
         "odometry_kitti.txt, chunk_sim3.json, report.json (and ate.json with --gt).");
  a.option("out", "", "output folder (default DIR/postopt)")
      .option("gt", "", "KITTI ground truth: also report ATE (Sim(3)-aligned) with and without loops")
      .option("plot", "", "with --gt: top-down PNG of ground truth, odometry and result")
      .flag("quiet", "no per-chunk progress");
  for (const FlagSpec& f : postopt_flags()) {
    if (*f.def) a.option(f.name, f.def, f.help);
    else a.flag(f.name, f.help);
  }
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().size() != 1) {
    std::fprintf(stderr, "%s", a.help_text().c_str());
    return kExitUsage;
  }
  const std::string dir = a.positional()[0];
  const std::string out = a.str("out").empty() ? dir + "/postopt" : a.str("out");
  PostoptOptions opt = postopt_options_from([&](const std::string& n) {
    for (const FlagSpec& f : postopt_flags())
      if (n == f.name && !*f.def) return std::string(a.has(n) ? "1" : "");
    return a.str(n);
  });
  auto t0 = std::chrono::steady_clock::now();
  ChunkStore store = ChunkStore::open(dir);
  // Odometry poses are written as they become final (nothing accumulates in memory).
  make_dirs(out);
  AtomicFile odo_file(out + "/odometry_kitti.txt");
  auto write_odometry = [&](const std::vector<int64_t>&, const std::vector<Eigen::Isometry3d>& poses) {
    char buf[512];
    for (const auto& p : poses) {
      const Eigen::Matrix4d& m = p.matrix();
      int n = std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", m(0, 0),
                            m(0, 1), m(0, 2), m(0, 3), m(1, 0), m(1, 1), m(1, 2), m(1, 3), m(2, 0), m(2, 1), m(2, 2), m(2, 3));
      odo_file.write(buf, size_t(n));
    }
  };
  auto progress = [&](size_t done, size_t total) {
    if (!a.has("quiet") && ((done - 1) % 10 == 0 || done == total))
      std::fprintf(stderr, "chunk %zu/%zu aligned\n", done, total);
  };
  // Loops only from the loop chunks the run stored (no network here).
  const PipelineResult res = run_backend(store, opt, stored_loop_runner(store), write_odometry, progress);
  const PostoptReport& rep = res.details;
  for (const auto& b : rep.bad_chunks)
    std::fprintf(stderr, "postopt: bad chunk %lld: %s\n", (long long)b.id, b.reason.c_str());
  const Trajectory& poses = res.poses;
  const Trajectory& odo = res.odometry;
  odo_file.commit();  // finish() emitted the last chunk's frames
  write_postopt_outputs(out, poses, rep, &res.chunk_to_world);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  size_t accepted = 0;
  for (const auto& l : rep.loops) accepted += l.verdict == "accepted";
  std::printf("postopt: %zu chunks, %zu frames, %zu loop candidates, %zu accepted, %.2f s -> %s\n", rep.n_chunks,
              rep.n_frames, rep.loops.size(), accepted, secs, out.c_str());
  if (a.has("gt")) {
    Trajectory gt = read_kitti(a.str("gt"));
    if (gt.size() != poses.size())
      throw Error(a.str("gt") + " has " + std::to_string(gt.size()) + " poses, the chunks cover " +
                  std::to_string(poses.size()) + " frames");
    auto aligned = [&](const Trajectory& t) { return apply_alignment(t, alignment_transform(t, gt, Alignment::kSim3)); };
    double L = path_length(gt);
    double e_odo = error_stats(ape_errors(gt, aligned(odo), PoseRelation::kTranslation)).rmse;
    double e_opt = error_stats(ape_errors(gt, aligned(poses), PoseRelation::kTranslation)).rmse;
    std::printf("ATE (Sim3-aligned): odometry %.3f m (%.3f %% of %.1f m), optimized %.3f m (%.3f %%)\n", e_odo,
                100 * e_odo / L, L, e_opt, 100 * e_opt / L);
    Json ate = Json::object();  // for scripts (tools/eval_loops.sh)
    ate["gt"] = a.str("gt");
    ate["path_m"] = L;
    ate["ate_odometry_m"] = e_odo;
    ate["ate_optimized_m"] = e_opt;
    write_file_atomic(out + "/ate.json", ate.dump(1) + "\n");
    if (a.has("plot")) {
      write_postopt_plot(a.str("plot"), gt, odo, poses);
    }
  }
  return kExitOk;
}

}  // namespace

FFVO_COMMAND(postopt, "long-horizon post-optimization from a chunk folder (loops, Sim(3) pose graph)", cmd_postopt);

}  // namespace ffvo::cli
