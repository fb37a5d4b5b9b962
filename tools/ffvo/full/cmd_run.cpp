// `ffvo run`: the main job. Frames -> chunks of network output (committed one by one, so
// --resume skips them) -> Sim(3) post-optimization with loop closure -> per-frame poses (KITTI
// and TUM) -> fused global cloud (PLY) -> top-down render (PNG) -> metrics (with ground truth)
// -> run manifest. Everything lands in one output folder, each file written atomically.
#include <sys/resource.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <thread>

#include "args.h"
#include "command.h"
#include "ffvo/map/cloud_io.h"
#include "ffvo/map/lod_cloud.h"
#include "ffvo/model/model.h"
#include "ffvo/pipeline/frame_source.h"
#include "ffvo/pipeline/pipeline.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/metrics.h"
#include "ffvo/postopt/postopt_config.h"
#include "ffvo/runtime/process_stats.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"
#include "depth_export.h"
#include "progress.h"
#include "run_export.h"
#include "run_outputs.h"
#include "run_settings.h"

namespace ffvo::cli {
namespace {

const char* kUsage =
    "usage: ffvo run INPUT --model MODEL.ffvo --out DIR [options]\n\n"
    "INPUT is an image folder (natural sort), a KITTI sequence folder (image_2/ or image_0/), a TUM\n"
    "folder (rgb.txt) or a video file (mp4, avi, mkv, mov, webm). DIR receives poses_kitti.txt,\n"
    "poses_tum.txt, map.ply, map_topdown.png, chunks/, postopt.json, metrics.json (with --gt),\n"
    "intrinsics.json, run_frames.json, manifest.json, sparse/0 with --colmap, depth/ with --depth,\n"
    "lod/ (the map's level-of-detail octree, for render/view --lod) with --lod.\n"
    "With --online the frames go through ffvo::Pipeline as a live feed would (the frame count is\n"
    "not told to it) and stdout gets one JSON line per completed chunk: its frames, their poses\n"
    "(KITTI rows, before loop closure) and the latency from its last frame in to its poses out,\n"
    "and one line per mid-drive loop-closure pass (--live-loops).\n\n"
    "examples:\n"
    "  ffvo run drive.mp4 --model models/ffvo_small_int8.ffvo --out out/drive --stride 3\n"
    "  ffvo run seq/ --model m.ffvo --out out/seq --gt seq/poses.txt\n"
    "  ffvo run frames/ --model m.ffvo --out out/run --resume   (after an interruption)\n"
    "  ffvo run seq/ --model m.ffvo --out out/seq --camera-height 1.65 --colmap   (metric, COLMAP)\n"
    "  ffvo run drive.mp4 --model m.ffvo --out out/live --online --realtime 10   (a 10 Hz live feed)";

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }


PoseHead parse_pose_head(const std::string& s) {
  if (s == "ffvo") return PoseHead::kFfvo;
  if (s == "pi3") return PoseHead::kPi3;
  throw Error("--pose-head: '" + s + "' is not ffvo or pi3");
}

// One JSON line per completed chunk (--online): the frames, their odometry poses as KITTI rows.
std::string chunk_line(const ChunkResult& r) {
  Json j = Json::object();
  j["chunk"] = (long long)r.chunk;
  j["begin"] = (long long)r.begin;
  j["end"] = (long long)r.end;
  j["resumed"] = r.resumed;
  j["final_frames"] = (long long)r.final_frames;
  Json poses = Json::array();
  for (const auto& p : r.poses) {
    Json row = Json::array();
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 4; ++k) row.push_back(p.matrix()(i, k));
    poses.push_back(row);
  }
  j["poses"] = poses;
  j["inlier_fraction"] = r.inlier_fraction;
  j["rel_rmse"] = r.rel_rmse;
  j["flagged"] = r.flagged;
  if (r.flagged) j["flag_reason"] = r.flag_reason;
  j["network_s"] = r.network_s;
  j["store_s"] = r.store_s;
  j["align_s"] = r.align_s;
  j["latency_s"] = r.latency_s;
  return j.dump();
}

// Image names for the exports: relative to the input folder, as the input files are named;
// a video's frames get frame_NNNNNN.png (its source frame number), to be extracted under that name.
exporter::RunFrames describe_frames(FrameSource& src) {
  exporter::RunFrames f;
  model::RgbImage first = src.read(0);
  f.input_width = first.width;
  f.input_height = first.height;
  for (int64_t i = 0; i < src.size(); ++i) {
    std::string path = src.frame_name(i);
    struct stat st;
    size_t slash = path.rfind('/');
    if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && slash != std::string::npos) {
      std::string dir = path.substr(0, slash);
      if (i == 0) f.image_dir = dir;
      if (dir == f.image_dir) {
        f.names.push_back(path.substr(slash + 1));
        continue;
      }
    }
    char b[32];
    std::snprintf(b, sizeof b, "frame_%06lld.png", (long long)src.source_index(i));
    f.names.push_back(b);
    if (i == 0) f.image_dir.clear();
  }
  return f;
}

int cmd_run(int argc, char** argv) {
  Args a(kUsage);
  declare_run_setting_flags(a);
  a.option("model", "", "weight blob (.ffvo)")
      .option("out", "", "output folder")
      .option("start", "0", "first input frame")
      .option("end", "-1", "one past the last input frame (-1: all)")
      .option("stride", "1", "use every n-th frame")
      .option("threads", "0", "worker threads (0: all cores)")
      .option("pose-head", "ffvo", "ffvo | pi3 (pi3's camera head: the ablation baseline)")
      .option("pose-units", "points", "points | scene: FFVO translations in the points' unit, or as the decoder gives them")
      .option("gt", "", "ground-truth trajectory (KITTI, TUM or EuRoC) for metrics and the render")
      .option("gt-format", "", "kitti | tum | euroc (default: from the file)")
      .option("voxel", "0", "map voxel size in output units (0: 1/100 of the median depth)")
      .option("render-size", "1600x1200", "top-down render size WxH")
      .option("intrinsics", "", "known camera: fx,fy,cx,cy (OpenCV pixels, input resolution) or a KITTI calib.txt")
      .option("camera-height", "", "metres above the road: scale trajectory and map to metres (docs/exports.md)")
      .flag("colmap", "also write the COLMAP sparse model sparse/0 (ffvo export colmap)")
      .flag("depth", "also write per-frame depth and confidence maps to depth/ (ffvo export depth)")
      .flag("lod", "also build lod/, the level-of-detail octree of map.ply (ffvo map lod), for render/view --lod")
      .flag("colmap-text", "with --colmap: the .txt files too")
      .flag("no-edge-filter", "keep pixels on depth / normal edges (pi3's edge filter is on by default)")
      .flag("no-loops", "skip loop detection and closure")
      .flag("no-map", "skip map fusion and rendering")
      .flag("resume", "keep the committed chunks of an interrupted run in --out")
      .flag("online", "feed the frames as a live stream; one JSON line per completed chunk on stdout")
      .option("realtime", "0", "with --online: pace the frames at this many per second (0: as fast as they are read)")
      .option("live-loops", "1", "with --online: a loop-closure pass every N chunks while the network is idle, one JSON line each (0: loops only at the end)")
      .flag("json", "print a JSON summary on stdout")
      .flag("quiet", "no progress or info messages")
      .flag("verbose", "debug messages");
  // The back end's loop-closure tunables (shared with `ffvo postopt`; docs/long_horizon.md).
  for (const postopt::FlagSpec& f : postopt::postopt_flags()) {
    if (std::string(f.name).rfind("loop-", 0) != 0) continue;
    if (*f.def) a.option(f.name, f.def, f.help);
    else a.flag(f.name, f.help);
  }
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().size() != 1 || a.str("model").empty() || a.str("out").empty()) {
    std::fprintf(stderr, "error: need INPUT, --model and --out\n\n%s", a.help_text().c_str());
    return kExitUsage;
  }
  set_log_level(a.has("quiet") ? LogLevel::Quiet : a.has("verbose") ? LogLevel::Debug : LogLevel::Info);
  install_interrupt_handler();
  const std::string input = a.positional()[0], out = a.str("out"), model_path = a.str("model");
  int rw = 0, rh = 0;
  if (std::sscanf(a.str("render-size").c_str(), "%dx%d", &rw, &rh) != 2 || rw < 16 || rh < 16)
    throw Error("--render-size: '" + a.str("render-size") + "' is not WxH");
  // The new outputs' options are checked before minutes of inference.
  double camera_height = 0;
  if (a.has("camera-height")) {
    camera_height = a.f("camera-height");
    if (!(camera_height > 0) || !std::isfinite(camera_height))
      throw Error("--camera-height: '" + a.str("camera-height") + "' must be a positive number of metres");
  }
  auto t_start = Clock::now();
  Json timings = Json::object();

  FrameSelection sel;
  sel.start = a.i("start");
  sel.end = a.i("end");
  sel.stride = a.i("stride");
  auto src = open_frame_source(input, sel);
  log_info("input: %s", src->description().c_str());

  // Ground truth first: a bad file should fail before minutes of inference.
  std::optional<postopt::Trajectory> gt;
  if (!a.str("gt").empty()) {
    auto fmt = a.str("gt-format").empty() ? postopt::guess_trajectory_format(a.str("gt"))
                                          : postopt::parse_trajectory_format(a.str("gt-format"));
    std::vector<int64_t> idx;
    for (int64_t i = 0; i < src->size(); ++i) idx.push_back(src->source_index(i));
    gt = select_ground_truth(postopt::read_trajectory(a.str("gt"), fmt), idx, a.str("gt"));
  }
  if (src->size() == 0) throw Error(input + ": no frames selected");
  exporter::RunFrames frames = describe_frames(*src);
  std::optional<exporter::Intrinsics> given_k;
  if (!a.str("intrinsics").empty())
    given_k = exporter::parse_intrinsics(a.str("intrinsics"), frames.input_width, frames.input_height);

  const bool online = a.has("online");
  const double realtime = a.f("realtime");
  if (online && a.has("json")) throw Error("--online and --json both write stdout; choose one");
  if (online && a.has("resume")) throw Error("--online cannot --resume (a live feed does not replay); run without it");
  if (!(realtime >= 0) || !std::isfinite(realtime)) throw Error("--realtime: '" + a.str("realtime") + "' is not a rate");
  if (realtime > 0 && !online) throw Error("--realtime needs --online");
  if (a.has("lod") && a.has("no-map")) throw Error("--lod builds from the fused map: not with --no-map");
  const long long live_loops = a.i("live-loops");
  if (live_loops < 0) throw Error("--live-loops: '" + a.str("live-loops") + "' is negative");
  if (a.str("pose-units") != "points" && a.str("pose-units") != "scene")
    throw Error("--pose-units: '" + a.str("pose-units") + "' is not points or scene");

  PipelineOptions po;
  po.model_path = model_path;
  po.threads = a.i("threads");
  po.settings = run_settings_request(a);
  po.pose_head = parse_pose_head(a.str("pose-head"));
  po.pose_in_point_units = a.str("pose-units") == "points";
  po.work_dir = out + "/chunks";
  po.expected_frames = online ? 0 : src->size();
  po.resume = a.has("resume");
  po.source_description = src->description();
  po.postopt = postopt::postopt_options_from([&](const std::string& n) -> std::string {
    for (const postopt::FlagSpec& f : postopt::postopt_flags())
      if (n == f.name) {
        if (std::string(f.name).rfind("loop-", 0) != 0) return f.def;  // not a run option: default
        return *f.def ? a.str(n) : std::string(a.has(n) ? "1" : "");
      }
    return "";
  });
  po.postopt.loops = !a.has("no-loops");
  po.live_loop_every = online ? int(live_loops) : 0;
  po.voxel = a.f("voxel");
  po.edge_filter = !a.has("no-edge-filter");

  make_dirs(out);
  remove_stale_temporaries(out);  // outputs a killed run was writing (poses, map, manifest)
  auto t = Clock::now();
  Pipeline pipe(po);
  timings["load_model_s"] = since(t);
  model::Model& net = pipe.model();
  log_info("model: %s (%s pose decoder, ISA %s)", model_path.c_str(), net.has_pose_decoder() ? "FFVO" : "no",
           isa_name(active_isa()));
  // Flags win, then the settings the model was trained for (blob metadata), then the built-ins.
  const model::RunSettings& rs = pipe.settings();
  log_info("settings: %s", rs.describe().c_str());
  if (online) {
    pipe.on_chunk([](const ChunkResult& r) {
      std::printf("%s\n", chunk_line(r).c_str());
      std::fflush(stdout);
    });
    pipe.on_loop_update([](const LoopUpdate& u) {
      Json j = Json::object();
      j["loop_update"] = true;
      j["chunks"] = (long long)u.chunks;
      j["frames"] = (unsigned long long)u.poses.size();
      j["candidates"] = (unsigned long long)u.candidates;
      j["accepted"] = (unsigned long long)u.accepted;
      j["seconds"] = u.seconds;
      std::printf("%s\n", j.dump().c_str());
      std::fflush(stdout);
    });
  }

  // Every frame through the pipeline; chunks run on its worker thread as their windows fill.
  t = Clock::now();
  {
    Progress progress("inference", src->size());
    for (int64_t i = 0; i < src->size(); ++i) {
      if (interrupted()) {
        log_info("interrupted: %lld chunk(s) committed in %s/chunks; run again with --resume",
                 (long long)pipe.stats().chunks_run + pipe.stats().chunks_resumed, out.c_str());
        return kExitInterrupted;  // the pipeline stops after the chunk the network is running
      }
      if (realtime > 0) std::this_thread::sleep_until(t + std::chrono::duration<double>(double(i) / realtime));
      model::RgbImage img = src->read(i);
      FrameView v;
      v.data = img.rgb.data();
      v.width = img.width;
      v.height = img.height;
      pipe.push(v, src->timestamp(i), src->frame_name(i));
      progress.update(i + 1);
    }
    progress.finish();
  }
  timings["frames_s"] = since(t);
  t = Clock::now();
  const PipelineResult& res = pipe.finish();  // the tail chunk, loops, pose graph
  timings["finish_s"] = since(t);
  const PipelineStats st = pipe.stats();
  timings["inference_s"] = st.network_s;
  timings["postopt_s"] = res.details.seconds_align + res.details.seconds_loops + res.details.seconds_graph;
  log_info("inference: %lld chunk(s) run, %lld resumed, network %.1f s", (long long)st.chunks_run,
           (long long)st.chunks_resumed, st.network_s);
  const postopt::ChunkStore& store = pipe.store();
  // Copies: the metric scale below rescales them.
  struct {
    postopt::Trajectory poses;
    std::vector<postopt::Sim3> chunk_to_world;
    const Json& report;
  } be{res.poses, res.chunk_to_world, res.report};
  if (online) {
    Json done = Json::object();
    done["finished"] = true;
    done["frames"] = (long long)st.frames_pushed;
    done["chunks"] = (long long)res.chunk_to_world.size();
    done["seconds"] = since(t_start);
    done["frames_per_s"] = double(st.frames_pushed) / std::max(1e-9, since(t_start) - timings.get_number("load_model_s"));
    std::printf("%s\n", done.dump().c_str());
    std::fflush(stdout);
  }

  // Intrinsics (and the camera height) from the stored point maps, then the metric scale.
  t = Clock::now();
  exporter::FocalOptions fo;
  exporter::GroundOptions go;
  fo.conf_threshold = go.conf_threshold = rs.conf.value;  // the map's own filter
  exporter::ChunkAnalysis an = exporter::analyse_chunks(store, fo, camera_height > 0 ? &go : nullptr);
  exporter::RunIntrinsics ri = exporter::make_run_intrinsics(an.focal, frames.input_width, frames.input_height,
                                                             given_k ? &*given_k : nullptr, a.str("intrinsics"));
  Json metric_report;
  if (camera_height > 0) {
    std::vector<double> chunk_scale;
    for (const auto& S : be.chunk_to_world) chunk_scale.push_back(S.s);
    exporter::MetricScale ms = exporter::metric_scale(an.heights, chunk_scale, camera_height);
    const postopt::Sim3 K{ms.factor, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
    for (auto& p : be.poses.poses) p.translation() *= ms.factor;
    for (auto& S : be.chunk_to_world) S = K * S;
    metric_report = ms.report;
    frames.metric = true;
    log_info("metric scale: x%.6g from %zu of %zu chunks with a road (camera %.3g m)", ms.factor, ms.usable_chunks,
             ms.chunks, camera_height);
    if (!ms.chunks_without_road.empty())
      log_info("metric scale: %zu chunk(s) without a usable road (listed in manifest.json)", ms.chunks_without_road.size());
  }
  timings["intrinsics_scale_s"] = since(t);
  if (ri.used.width > 0)
    log_info("intrinsics (%s): fx %.2f fy %.2f cx %.2f cy %.2f at %dx%d", ri.given ? "given" : "estimated", ri.used.fx,
             ri.used.fy, ri.used.cx, ri.used.cy, ri.used.width, ri.used.height);
  else
    log_info("intrinsics: no chunk had enough confident points to estimate them (exports need --intrinsics)");
  {
    postopt::ChunkData c0 = store.read(postopt::ChunkKind::kSequential, 0, postopt::kChunkMeta);
    frames.net_width = c0.width;
    frames.net_height = c0.height;
  }
  frames.conf_threshold = rs.conf.value;
  frames.chunk_to_world = be.chunk_to_world;
  write_file_atomic(out + "/intrinsics.json", exporter::run_intrinsics_json(ri).dump(2) + "\n");
  write_file_atomic(out + "/run_frames.json", exporter::run_frames_json(frames).dump(1) + "\n");
  postopt::write_kitti(out + "/poses_kitti.txt", be.poses);
  postopt::write_tum(out + "/poses_tum.txt", be.poses);
  write_file_atomic(out + "/postopt.json", be.report.dump(2) + "\n");

  Json summary = Json::object();
  summary["frames"] = (long long)src->size();
  summary["chunks"] = (unsigned long long)res.chunk_to_world.size();
  postopt::Sim3 to_gt;
  if (gt) {
    Json m = trajectory_metrics(be.poses, *gt);
    write_file_atomic(out + "/metrics.json", m.dump(2) + "\n");
    to_gt = postopt::alignment_transform(be.poses, *gt, postopt::Alignment::kSim3);
    summary["metrics"] = m;
    log_info("ATE (Sim(3)) %.3f m over %.0f m", m.at("ate_sim3_m").get_number("rmse"),
             m.get_number("gt_path_length_m"));
  }

  if (!a.has("no-map")) {
    t = Clock::now();
    FusedMap fr = pipe.fuse_map();  // the model's confidence threshold, --voxel, the edge filter
    map::write_cloud(out + "/map.ply", fr.cloud);
    timings["fusion_s"] = since(t);
    t = Clock::now();
    render_top_down(out + "/map_topdown.png", fr.cloud, be.poses, gt ? &*gt : nullptr, to_gt, rw, rh,
                    frames.metric || gt);  // aligned to ground truth: metres too
    timings["render_s"] = since(t);
    summary["map_points"] = (unsigned long long)fr.cloud.size();
    summary["voxel"] = fr.voxel;
    log_info("map: %zu points (voxel %.3g), %s/map.ply, %s/map_topdown.png", fr.cloud.size(), fr.voxel,
             out.c_str(), out.c_str());
    if (a.has("lod")) {
      t = Clock::now();
      map::LodBuilder lb(out + "/lod");
      map::add_cloud(lb, fr.cloud, out + "/map.ply");
      const map::LodBuildStats ls = lb.finish();
      timings["lod_s"] = since(t);
      log_info("map: %s/lod (%llu nodes, %u levels, %.1f MiB)", out.c_str(), (unsigned long long)ls.nodes,
               ls.levels, double(ls.bytes) / (1024.0 * 1024.0));
    }
  }
  timings["total_s"] = since(t_start);

  Json manifest = Json::object();
  manifest["ffvo_version"] = FFVO_VERSION;
  manifest["command"] = "run";
  manifest["input"] = input;
  manifest["source"] = src->description();
  manifest["model"] = model_path;
  manifest["model_config"] = model::model_config_json(net.config());
  manifest["isa"] = isa_name(active_isa());
  manifest["cpu"] = cpu_features().brand;
  manifest["threads"] = a.i("threads");
  manifest["network_input"] = std::to_string(st.network_width) + "x" + std::to_string(st.network_height);
  manifest["chunk_size"] = rs.chunk.value;
  manifest["overlap"] = rs.overlap.value;
  manifest["online"] = online;
  manifest["conf"] = rs.conf.value;
  Json from = Json::object();  // where each setting came from: a flag, the model, a built-in
  from["width"] = rs.width.from;
  from["chunk"] = rs.chunk.from;
  from["overlap"] = rs.overlap.from;
  from["conf"] = rs.conf.from;
  manifest["settings_from"] = from;
  manifest["pose_head"] = a.str("pose-head");
  manifest["pose_units"] = a.str("pose-units");
  manifest["resumed_chunks"] = (long long)st.chunks_resumed;
  manifest["units"] = frames.metric ? "metres" : "arbitrary";
  manifest["intrinsics"] = exporter::run_intrinsics_json(ri).at("camera");
  if (ri.used.width > 0) manifest["intrinsics"]["source"] = ri.given ? "given" : "estimated";
  if (camera_height > 0) manifest["metric_scale"] = metric_report;
  manifest["timings"] = timings;
  manifest["peak_rss_mib"] = peak_rss_mib();
  manifest["summary"] = summary;
  write_file_atomic(out + "/manifest.json", manifest.dump(2) + "\n");
  if (a.has("colmap") || a.has("colmap-text")) {
    exporter::ColmapExportOptions eo;
    eo.text = a.has("colmap-text");
    eo.edge_filter = !a.has("no-edge-filter");
    exporter::ColmapModel m = exporter::build_colmap_model(out, eo);
    std::string dir = exporter::write_colmap_export(m, out, out, eo.text);
    log_info("COLMAP model: %s (%zu images, %zu points)", dir.c_str(), m.images.size(), m.points.size());
  }
  if (a.has("depth")) {
    exporter::DepthExportSummary d = exporter::write_depth_export(out, out);
    log_info("depth maps: %s (%zu frames, %s)", d.dir.c_str(), d.frames, d.metric ? "16-bit PNG, mm" : "float32 PFM");
  }
  if (a.has("json")) std::printf("%s\n", manifest.dump(2).c_str());
  log_info("done in %.1f s: %s/poses_kitti.txt", since(t_start), out.c_str());
  return kExitOk;
}

}  // namespace
}  // namespace ffvo::cli

FFVO_COMMAND(run, "video or frames -> poses, map, render, metrics (the main job)", ffvo::cli::cmd_run);
