// ffvo render: a point cloud and trajectories -> PNG through the offscreen (OSMesa) backend.
// ffvo view shares everything here but the backend (cmd_view.cpp calls render_or_view).
//
// Inputs: --cloud (PLY/PCD), --traj / --gt (KITTI, TUM or EuRoC through postopt's readers), or
// a synthetic cloud along the trajectory: --synth-points N (a street sampled directly) or
// --synth-stream (per-frame point maps ray cast in a static map::StreetWorld, fused through
// map::VoxelMap chunk by chunk:
// the streaming-memory measurement).
// A run folder as argument (`ffvo render RUN_DIR --inspect`, `ffvo view RUN_DIR`) draws its
// chunks' aligned point maps instead (inspect_command.h). --lod DIR draws a level-of-detail
// octree (`ffvo map lod`) out of core under the point budget instead of a cloud.
#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "args.h"
#include "command.h"
#include "ffvo/map/cloud_io.h"
#include "ffvo/map/frame_export.h"
#include "ffvo/map/lod_octree.h"
#include "ffvo/map/synthetic_cloud.h"
#include "ffvo/map/synthetic_scene.h"
#include "ffvo/map/voxel_map.h"
#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/runtime/process_stats.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"
#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/framing.h"
#include "ffvo/viewer/lod_view.h"
#include "ffvo/viewer/offscreen.h"
#include "ffvo/viewer/window.h"
#include "inspect_command.h"
#include "render_video.h"

namespace ffvo::cli {

int render_or_view(int argc, char** argv, bool window);

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Process CPU time, all threads (llvmpipe renders on as many threads as there are cores): on a
// loaded machine this, not the wall clock, says what the work costs.
double cpu_seconds() { return double(std::clock()) / CLOCKS_PER_SEC; }


// A trajectory kept alive for the viewer's plain arrays.
struct TrajectoryArrays {
  std::vector<double> positions, rotations;
  std::vector<Eigen::Matrix4d> poses;
};

TrajectoryArrays load_trajectory(const std::string& path, const std::string& format, double scale) {
  const postopt::TrajectoryFormat f = format == "auto" ? postopt::guess_trajectory_format(path)
                                                       : postopt::parse_trajectory_format(format);
  const postopt::Trajectory t = postopt::read_trajectory(path, f);
  postopt::check_trajectory(t, path);
  if (t.size() == 0) throw file_error(path, "the trajectory has no poses");
  TrajectoryArrays a;
  for (const Eigen::Isometry3d& p : t.poses) {
    const Eigen::Vector3d c = p.translation() * scale;
    a.positions.insert(a.positions.end(), {c.x(), c.y(), c.z()});
    const Eigen::Matrix3d r = p.linear();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a.rotations.push_back(r(i, j));
    Eigen::Matrix4d m = p.matrix();
    m.topRightCorner<3, 1>() = c;
    a.poses.push_back(m);
  }
  return a;
}

viewer::Vec3 parse_vec3(const std::string& s, const std::string& flag) {
  viewer::Vec3 v;
  char extra = 0;
  if (std::sscanf(s.c_str(), "%lf,%lf,%lf%c", &v.x, &v.y, &v.z, &extra) != 3 || !std::isfinite(norm(v)) ||
      norm(v) == 0)
    throw Error("--" + flag + " must be three numbers x,y,z, not all zero (got '" + s + "')");
  return v;
}

// Fuses corridor point maps (map::corridor_point_map) rendered from every pose, `chunk` frames
// at a time, and reports what the stream cost.
map::Cloud fuse_synthetic_stream(const TrajectoryArrays& traj, const viewer::Vec3& up, const Args& a) {
  map::Pinhole cam;
  cam.width = a.i("synth-width");
  cam.height = a.i("synth-height");
  if (cam.width < 8 || cam.height < 8) throw Error("--synth-width/--synth-height must be at least 8");
  // KITTI's 1241x376 camera (fx = 718.9) scaled to the point-map width, as pi3 sees it.
  cam.fx = cam.fy = 718.856 * cam.width / 1241.0;
  cam.cx = cam.width / 2.0;
  cam.cy = cam.height / 2.0;
  const int chunk = a.i("chunk");
  if (chunk < 1) throw Error("--chunk must be at least 1");
  map::FilterOptions filter;
  filter.conf_threshold = float(a.f("conf-threshold"));
  filter.edge_filter = !a.has("no-edge-filter");
  map::VoxelMap fused(a.f("voxel"), filter);
  const std::string export_dir = a.str("export-frames");
  const int export_every = a.i("export-every");
  if (!export_dir.empty()) make_dirs(export_dir);
  const auto t0 = Clock::now();
  const size_t n = traj.poses.size();
  std::vector<Eigen::Vector3d> path;
  for (size_t i = 0; i < n; ++i) path.push_back(traj.poses[i].topRightCorner<3, 1>());
  const map::StreetWorld world(path, Eigen::Vector3d(up.x, up.y, up.z));
  std::vector<map::PointMap> frames;
  for (size_t start = 0; start < n; start += size_t(chunk)) {
    frames.clear();
    for (size_t i = start; i < std::min(n, start + size_t(chunk)); ++i)
      frames.push_back(world.render(cam, traj.poses[i], int32_t(i)));
    std::vector<map::PointMapView> views;
    for (const map::PointMap& f : frames) views.push_back(f.view());
    fused.add_chunk(views);
    if (!export_dir.empty() && export_every > 0)
      for (const map::PointMap& f : frames)
        if (f.frame % export_every == 0) {
          char name[64];
          std::snprintf(name, sizeof name, "/frame_%06d.ply", f.frame);
          map::write_cloud(export_dir + name, map::frame_world_cloud(f.view(), filter));
        }
  }
  const map::FusionStats& st = fused.stats();
  double length = 0;
  for (size_t i = 1; i < n; ++i) {
    const double* p = traj.positions.data() + i * 3;
    length += std::sqrt((p[0] - p[-3]) * (p[0] - p[-3]) + (p[1] - p[-2]) * (p[1] - p[-2]) +
                        (p[2] - p[-1]) * (p[2] - p[-1]));
  }
  std::printf("stream: %llu frames (%dx%d), %.2f km, %llu pixels, %llu fused, %llu voxels of %.3g, "
              "grid %.1f MiB, %.1f s, peak RSS %.1f MiB\n",
              (unsigned long long)st.frames, cam.width, cam.height, length / 1000,
              (unsigned long long)st.pixels, (unsigned long long)st.points_fused,
              (unsigned long long)st.voxels, fused.voxel_size(), fused.memory_bytes() / 1048576.0,
              since(t0), peak_rss_mib());
  return fused.extract(uint32_t(a.i("min-count")));
}

// Whether lengths are metres: --metric / --units m, or, with --units auto, the "units" field of
// the manifest.json that `ffvo run` writes next to map.ply ("metres" after --camera-height).
bool input_is_metric(const Args& a, const std::string& lod_dir) {
  const std::string u = a.str("units");
  if (u != "auto" && u != "m" && u != "units") throw Error("--units must be auto, m or units, not '" + u + "'");
  if (a.has("metric")) {
    if (u == "units") throw Error("--metric contradicts --units units");
    return true;
  }
  if (u != "auto") return u == "m";
  std::string cloud = lod_dir.empty() ? a.str("cloud") : lod_dir;  // RUN/map.ply, RUN/lod: RUN/manifest.json
  while (cloud.size() > 1 && cloud.back() == '/') cloud.pop_back();
  if (cloud.empty()) return false;
  const size_t slash = cloud.find_last_of('/');
  const std::string manifest = (slash == std::string::npos ? std::string(".") : cloud.substr(0, slash)) + "/manifest.json";
  std::ifstream f(manifest);
  if (!f) return false;
  std::stringstream ss;
  ss << f.rdbuf();
  const Json m = Json::parse(ss.str(), manifest);  // a damaged manifest is an error, not "units"
  const Json* units = m.find("units");
  return units && units->is_string() && units->as_string() == "metres";
}

// --lod DIR: a LOD folder, or a run folder holding one in lod/ (`ffvo run --lod`, `ffvo map lod RUN_DIR`).
// Anything else goes to the reader, whose error names the file it missed.
std::string resolve_lod_dir(const std::string& dir) {
  std::error_code ec;  // a path that cannot be checked goes to the reader as it is
  if (!std::filesystem::is_regular_file(dir + "/lod.json", ec) && std::filesystem::is_regular_file(dir + "/lod/lod.json", ec)) return dir + "/lod";
  return dir;
}

// "median X ms, p90 Y ms (frames A-B)" of per-frame times in milliseconds over [from, to).
std::string frame_time_stats(const std::vector<double>& ms, size_t from, size_t to) {
  to = std::min(to, ms.size());
  if (from >= to) return "no frames";
  std::vector<double> v(ms.begin() + long(from), ms.begin() + long(to));
  std::sort(v.begin(), v.end());
  char buf[96];
  std::snprintf(buf, sizeof buf, "median %.1f ms, p90 %.1f ms (frames %zu-%zu)", v[v.size() / 2],
                v[std::min(v.size() - 1, size_t(0.9 * double(v.size())))], from, to - 1);
  return buf;
}

void add_options(Args& a, bool window) {
  a.option("cloud", "", "point cloud, .ply or .pcd")
      .option("lod", "", "level-of-detail folder (ffvo map lod) or a run folder with lod/: drawn out of core "
                         "under --max-points (default 5000000)")
      .option("traj", "", "estimated trajectory (camera-to-world poses)")
      .option("gt", "", "ground-truth trajectory")
      .option("traj-format", "auto", "auto, kitti, tum or euroc (for --traj and --gt)")
      .option("scale-traj", "1", "multiply trajectory positions by this (synthetic runs)")
      .option("synth-points", "", "synthesize a street cloud of N points along the first trajectory")
      .flag("synth-stream", "fuse point maps ray cast in a synthetic street along the first trajectory")
      .option("synth-width", "518", "synthetic point-map width")
      .option("synth-height", "154", "synthetic point-map height")
      .option("chunk", "32", "frames per fusion chunk")
      .option("voxel", "0.1", "fusion voxel size")
      .option("conf-threshold", "0.1", "keep pixels with sigmoid(conf) above this")
      .flag("no-edge-filter", "keep depth/normal edge pixels")
      .option("min-count", "1", "keep voxels seen at least this many times")
      .option("export-frames", "", "folder for per-frame aligned point maps (PLY)")
      .option("export-every", "100", "export every N-th frame")
      .option("save-cloud", "", "write the (synthesized / filtered) cloud to this .ply or .pcd")
      .option("sor", "", "statistical outlier removal NEIGHBOURS,STD_RATIO, e.g. 20,2.0")
      .option("view", "top", "top, chase or orbit")
      .option("frame", "0", "frame the chase view follows / the orbit centres on (with --orbit-frame)")
      .flag("orbit-frame", "orbit around --frame instead of the content's centre")
      .option("yaw", "-60", "orbit yaw, degrees")
      .option("pitch", "35", "orbit pitch, degrees")
      .option("distance", "", "orbit distance (default: fits the content)")
      .option("up", "", "world up x,y,z (default: from the trajectory's rotations, else 0,0,1)")
      .option("color", "rgb", "rgb, height, confidence, frame, mono or chunk (a run folder: chunk)")
      .flag("edl", "eye-dome lighting (default for uncoloured views: mono, or rgb on a cloud without colours)")
      .flag("no-edl", "no eye-dome lighting")
      .option("edl-strength", "1", "eye-dome lighting strength")
      .option("edl-radius", "1.5", "eye-dome lighting neighbour distance, pixels")
      .option("width", window ? "1280" : "1920", "image width")
      .option("height", window ? "720" : "1080", "image height")
      .option("point-size", "auto", "point size, pixels (auto: closes the gaps of a sparse cloud, 1..6)")
      .option("units", "auto", "m or units: what the scale bar and legend say (auto: the run's manifest.json)")
      .flag("metric", "the input is in metres (same as --units m)")
      .option("line-width", "", "trajectory line width, pixels (default: 3 per 1080 rows)")
      .option("max-points", "0", "point budget; above it every k-th point is drawn (the legend says so)")
      .option("lod-error", "", "--lod: refine a node while its sample spacing is above this many pixels "
                               "(default: the point size; smaller draws more points, up to the budget)")
      .option("frustums-every", "0", "a camera frustum every N poses (0: about 40 per trajectory)")
      .flag("no-frustums", "no camera frustums")
      .flag("no-trajectories", "no trajectory lines (the chase view still follows the first)")
      .flag("no-grid", "no ground grid")
      .flag("no-scale-bar", "no scale bar")
      .flag("no-legend", "no legend");
  add_inspect_options(a);
  if (window)
    a.option("screenshot-dir", ".", "folder for screenshots (key P)")
        .option("frames", "0", "exit after this many frames (0: until closed)")
        .flag("play", "start the follow-camera playback")
        .option("screenshot-at-exit", "", "write the last frame to this PNG")
        .option("keys", "", "press these keys first, e.g. ']]W' (letters, digits, [ and ] as on the keyboard; scripted use)")
        .flag("bench", "with --frames N: frame times (median, p90) with the view still, then moving; peak RSS");
  else
    a.option("out", "", "output PNG").flag("bench", "print a timing breakdown and the peak RSS")
        .option("video", "", "fly-through video (.mp4, .mov, .mkv or .avi) instead of a PNG: chase or orbit view")
        .option("fps", "30", "video frames per second")
        .option("size", "1280x720", "video frame size WxH (even numbers)")
        .option("stride", "1", "video: one frame every N poses");
}

}  // namespace

int render_or_view(int argc, char** argv, bool window) {
  const char* name = window ? "view" : "render";
  Args a(window ? "usage: ffvo view [--cloud FILE | --lod DIR] [--traj FILE] [--gt FILE] [options]\n"
                  "       ffvo view RUN_DIR [--chunks A:B] [--inspect-frames A:B] [--worst] [--color chunk] [options]\n"
                  "Opens a window (needs an X server) on a point cloud and trajectories, or on the aligned\n"
                  "point maps of a finished `ffvo run` folder. Keys: 1-6 colour (rgb, height, confidence,\n"
                  "frame, mono, chunk), C cycle colours, V view, T trajectories, F frustums, G grid,\n"
                  "B scale bar, L legend, +/- point size, SPACE playback, LEFT/RIGHT frame, P screenshot,\n"
                  "R reset, ESC quit; drag orbits/pans, wheel zooms. On a run folder also: ] or PAGE DOWN\n"
                  "next chunk (alone), [ or PAGE UP previous chunk, A all chosen chunks / one, W the chunk\n"
                  "pair with the worst alignment."
                : "usage: ffvo render --out FILE.png|--video FILE.mp4 [--cloud FILE | --lod DIR] [--traj FILE] [--gt FILE] [options]\n"
                  "       ffvo render RUN_DIR --inspect --out FILE.png [--chunks A:B] [--inspect-frames A:B] [--worst]\n"
                  "Renders a point cloud and trajectories offscreen (OSMesa, no display needed) to a PNG,\n"
                  "or with --video OUT.mp4 to a chase (or --view orbit) fly-through along the trajectory.\n"
                  "With a run folder: its chunks' aligned point maps (colour by chunk by default), the\n"
                  "--frame's input image in its frustum, each chunk's alignment as text, loop edges;\n"
                  "--max-points is then the load budget (default 2000000) and --conf-threshold defaults to the run's.");
  add_options(a, window);
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  const bool inspect = a.has("inspect") || !a.positional().empty();
  if (a.positional().size() > (inspect ? 1u : 0u))
    throw Error(std::string(name) + ": unexpected argument '" + a.positional()[inspect ? 1 : 0] + "'");
  if (inspect && a.positional().empty()) throw Error(std::string(name) + ": --inspect needs a run folder: ffvo " + name + " RUN_DIR --inspect");
  if (!inspect && (a.has("chunks") || a.has("inspect-frames") || a.has("worst")))
    throw Error(std::string(name) + ": --chunks, --inspect-frames and --worst need a run folder (ffvo " + name + " RUN_DIR)");
  if (inspect && (!a.str("cloud").empty() || !a.str("traj").empty() || !a.str("gt").empty() || a.has("synth-points") ||
                  a.has("synth-stream") || a.has("lod")))
    throw Error(std::string(name) + ": a run folder brings its own points and poses; drop --cloud/--lod/--traj/--gt/--synth-*");
  const auto t_start = Clock::now();
  const double cpu_start = cpu_seconds();
  const std::string out = window ? "" : a.str("out");
  const std::string video = window ? "" : a.str("video");
  if (!window && out.empty() && video.empty()) throw Error("render: --out FILE.png is required (or --video FILE.mp4)");
  if (!out.empty() && !video.empty()) throw Error("render: give --out or --video, not both");

  std::unique_ptr<InspectSession> session;
  if (inspect) session = start_inspection(a, a.positional()[0]);  // before any output is opened
  const double scale = a.f("scale-traj");
  if (!(scale > 0)) throw Error("--scale-traj must be positive");
  TrajectoryArrays est, gt;
  if (!a.str("traj").empty()) est = load_trajectory(a.str("traj"), a.str("traj-format"), scale);
  if (!a.str("gt").empty()) gt = load_trajectory(a.str("gt"), a.str("traj-format"), scale);
  const TrajectoryArrays& first = !est.poses.empty() ? est : gt;

  map::Cloud cloud;
  const int n_sources = !a.str("cloud").empty() + a.has("synth-points") + a.has("synth-stream") + a.has("lod");
  if (n_sources > 1) throw Error("use one of --cloud, --lod, --synth-points and --synth-stream");
  if (a.has("lod") && (a.has("sor") || a.has("save-cloud")))
    throw Error("--sor and --save-cloud need the whole cloud (--cloud), not --lod");
  if (!a.str("export-frames").empty() && !a.has("synth-stream"))
    throw Error("--export-frames needs --synth-stream (frames exist only in the stream)");
  viewer::Vec3 up{0, 0, 1};
  viewer::TrajectoryView first_view;
  first_view.count = first.poses.size();
  first_view.rotations = first.rotations.empty() ? nullptr : first.rotations.data();
  up = a.str("up").empty() ? viewer::up_from_rotations(first_view, up) : parse_vec3(a.str("up"), "up");
  if (!a.str("cloud").empty()) {
    cloud = map::read_cloud(a.str("cloud"));
  } else if (a.has("synth-points") || a.has("synth-stream")) {
    if (first.poses.empty()) throw Error("--synth-points/--synth-stream need --traj or --gt");
    if (a.has("synth-stream")) {
      cloud = fuse_synthetic_stream(first, up, a);
    } else {
      const long long n = a.i("synth-points");
      if (n < 1) throw Error("--synth-points must be positive");
      std::vector<Eigen::Vector3d> path;
      for (size_t i = 0; i < first.poses.size(); ++i)
        path.emplace_back(first.positions[i * 3], first.positions[i * 3 + 1], first.positions[i * 3 + 2]);
      cloud = map::synthesize_street_cloud(path, Eigen::Vector3d(up.x, up.y, up.z), size_t(n));
    }
  }
  if (!a.str("sor").empty()) {
    int k = 0;
    double ratio = 0;
    char extra = 0;
    if (std::sscanf(a.str("sor").c_str(), "%d,%lf%c", &k, &ratio, &extra) != 2)
      throw Error("--sor must be NEIGHBOURS,STD_RATIO, e.g. 20,2.0 (got '" + a.str("sor") + "')");
    const size_t before = cloud.size();
    cloud = map::remove_statistical_outliers(cloud, k, ratio);
    std::printf("outlier removal: %zu of %zu points kept\n", cloud.size(), before);
  }
  if (!a.str("save-cloud").empty()) {
    map::write_cloud(a.str("save-cloud"), cloud);
    std::printf("wrote %s (%zu points)\n", a.str("save-cloud").c_str(), cloud.size());
  }
  // The octree stays on disk; only its top levels are read here, as the points that frame the
  // views and set the colour range; draws read the nodes they need.
  std::unique_ptr<map::LodOctree> lod;
  viewer::LodSample lod_points;
  const std::string lod_dir = a.has("lod") ? resolve_lod_dir(a.str("lod")) : "";
  if (!lod_dir.empty()) {
    lod.reset(new map::LodOctree(lod_dir));
    lod_points = viewer::lod_sample(*lod);
  }
  const double load_s = since(t_start);
  const double load_cpu = cpu_seconds() - cpu_start;

  viewer::Scene scene;
  scene.up = up;
  if (session) {
    scene = session->scene.scene();
    up = scene.up;
    if (!a.str("up").empty()) scene.up = up = parse_vec3(a.str("up"), "up");
  }
  if (!cloud.empty()) {
    scene.points.count = cloud.size();
    scene.points.xyz = cloud.positions.data()->data();
    scene.points.rgb = cloud.colors.empty() ? nullptr : cloud.colors.data()->data();
    scene.points.confidence = cloud.confidence.empty() ? nullptr : cloud.confidence.data();
    scene.points.frame = cloud.frame.empty() ? nullptr : cloud.frame.data();
  }
  if (lod) {
    scene.points = lod_points.view();
    scene.lod = lod.get();
  }
  auto add_traj = [&](const TrajectoryArrays& t, std::array<uint8_t, 3> rgb, const char* label) {
    if (t.poses.empty()) return;
    viewer::TrajectoryView v;
    v.count = t.poses.size();
    v.positions = t.positions.data();
    v.rotations = t.rotations.data();
    v.rgb = rgb;
    v.label = label;
    scene.trajectories.push_back(v);
  };
  add_traj(est, viewer::kEstimateColour, "ESTIMATE");
  add_traj(gt, viewer::kGroundTruthColour, "GROUND TRUTH");
  viewer::check_scene(scene, session ? a.positional()[0]
                             : lod  ? lod_dir
                             : a.str("cloud").empty() ? "input" : a.str("cloud"));

  viewer::RenderOptions opt;
  opt.colour = viewer::parse_colour_mode(session && !a.has("color") ? "chunk" : a.str("color"));
  if (session && a.has("worst") && !a.has("color")) opt.colour = viewer::ColourMode::kChunk;
  if (lod) viewer::check_lod_colour_mode(*lod, opt.colour);
  const bool auto_point_size = a.str("point-size") == "auto";
  opt.point_size = auto_point_size ? 1.0f : float(a.f("point-size"));
  if (!(opt.point_size >= 1 && opt.point_size <= 64)) throw Error("--point-size must be in 1..64 or auto");
  opt.metric = session ? (a.has("metric") || a.str("units") == "m" || (a.str("units") == "auto" && session->run.frames.metric))
                      : input_is_metric(a, lod_dir);
  if (a.has("edl") && a.has("no-edl")) throw Error("--edl and --no-edl contradict each other");
  const bool uncoloured = opt.colour == viewer::ColourMode::kMono ||
                          (opt.colour == viewer::ColourMode::kRgb && !scene.points.rgb);
  opt.edl = a.has("edl") || (uncoloured && !a.has("no-edl"));
  opt.edl_strength = float(a.f("edl-strength"));
  opt.edl_radius = float(a.f("edl-radius"));
  if (!(opt.edl_strength >= 0 && opt.edl_strength <= 100)) throw Error("--edl-strength must be in 0..100");
  if (!(opt.edl_radius >= 1 && opt.edl_radius <= 8)) throw Error("--edl-radius must be in 1..8 pixels");
  const int width = a.i("width"), height = a.i("height");
  opt.line_width = a.str("line-width").empty() ? float(std::max(2.0, 3.0 * height / 1080.0))
                                               : float(a.f("line-width"));
  const long long budget = lod && !a.has("max-points") ? 5000000 : a.i("max-points");
  if (budget < 0) throw Error("--max-points must not be negative");
  opt.point_budget = session ? 0 : size_t(budget);  // inspecting: the budget applied when loading
  if (a.has("lod-error")) {
    if (!lod) throw Error("--lod-error needs --lod");
    opt.lod_error_px = float(a.f("lod-error"));
    if (!(opt.lod_error_px > 0 && opt.lod_error_px <= 64)) throw Error("--lod-error must be in (0, 64] pixels");
  }
  // What the automatic point size expects to be drawn: the budget, or every point (a LOD: of the tree).
  const size_t points_total = lod ? size_t(lod->info().points) : scene.points.count;
  const size_t expect_drawn = opt.point_budget ? std::min(opt.point_budget, points_total) : points_total;
  const int every = a.i("frustums-every");
  if (every < 0) throw Error("--frustums-every must not be negative");
  opt.frustum_every = size_t(every);
  opt.show_frustums = !a.has("no-frustums");
  opt.show_trajectories = !a.has("no-trajectories");
  opt.show_grid = !a.has("no-grid");
  opt.show_scale_bar = !a.has("no-scale-bar");
  opt.show_legend = !a.has("no-legend");

  const std::string view = a.str("view");
  // Inspecting, --frame is a frame of the run and the trajectory starts at the first shown one.
  const int frame = session ? int(session->scene.image_frame() - session->scene.first_frame()) : a.i("frame");
  if (frame < 0) throw Error("--frame must not be negative");
  if (window) {
    viewer::WindowOptions w;
    w.width = width;
    w.height = height;
    w.screenshot_dir = a.str("screenshot-dir");
    w.view = view == "top" ? viewer::ViewMode::kTopDown : view == "chase" ? viewer::ViewMode::kChase
             : view == "orbit" ? viewer::ViewMode::kOrbit
                               : throw Error("--view must be top, chase or orbit, not '" + view + "'");
    if (auto_point_size)  // sized for the fitted orbit, the view with the most on screen
      opt.point_size = viewer::auto_point_size(
          scene, viewer::orbit_camera(scene, viewer::orbit_fit(scene), width, height), expect_drawn);
    viewer::WindowViewer v(scene, opt, w);
    if (session) v.set_key_handler(inspect_keys(session.get()));
    for (char ch : a.str("keys")) {  // GLFW codes of letters, digits, [ and ] are their upper-case ASCII
      const int code = std::toupper(static_cast<unsigned char>(ch));
      if (!std::isalnum(code) && code != '[' && code != ']')
        throw Error(std::string("--keys: '") + ch + "' is not a letter, digit, [ or ]");
      v.key(code);
    }
    for (int k = 0; k < frame; ++k) v.key(262 /* GLFW_KEY_RIGHT */);
    if (a.has("play")) v.key(32 /* GLFW_KEY_SPACE */);
    const int frames = a.i("frames");
    if (a.has("bench") && frames < 4) throw Error("view --bench needs --frames N (at least 4)");
    // --bench: the first half of the frames with the view still (timed once the picture is
    // complete: a LOD loads a little each frame), the second half moving (chase: one pose a
    // frame; orbit: 2 degrees a frame; top: a pan of 1 % of the width a frame), each frame timed
    // around step().
    std::vector<double> frame_ms;
    size_t complete_at = 0;  // first frame that drew every node it selected
    bool complete = false;
    for (int k = 0; frames <= 0 || k < frames; ++k) {
      if (a.has("bench") && k >= frames / 2) {
        if (v.view_mode() == viewer::ViewMode::kChase) v.key(262 /* GLFW_KEY_RIGHT */);
        else v.drag(v.view_mode() == viewer::ViewMode::kOrbit ? 6.67 : width / 100.0, 0, false);
      }
      const auto t0 = Clock::now();
      const bool open = v.step();
      frame_ms.push_back(1000 * since(t0));
      if (!complete && v.render_stats().nodes_drawn == v.render_stats().nodes_selected)
        complete = true, complete_at = size_t(k);
      if (!open) break;
    }
    if (a.has("bench")) {
      const size_t half = size_t(frames) / 2;
      const size_t still_from = std::max(size_t(frames) / 10, complete ? complete_at + 1 : half);
      const viewer::RenderStats& st = v.render_stats();
      std::printf("bench: window %dx%d, %zu frames, point size %g: picture complete after %s frames; still %s; "
                  "moving %s; %zu of %zu points drawn",
                  width, height, frame_ms.size(), opt.point_size,
                  complete ? std::to_string(complete_at + 1).c_str() : "more than all",
                  frame_time_stats(frame_ms, still_from, half).c_str(),
                  frame_time_stats(frame_ms, half, frame_ms.size()).c_str(), st.points_drawn, st.points_total);
      if (st.lod)
        std::printf(", nodes: %zu drawn of %zu selected, %zu loaded, %zu cached (%zu points, peak %zu)",
                    st.nodes_drawn, st.nodes_selected, st.nodes_loaded, st.nodes_cached, st.points_cached,
                    st.peak_points_cached);
      std::printf("; peak RSS %.0f MiB\n", peak_rss_mib());
    }
    if (!a.str("screenshot-at-exit").empty()) {
      v.render_frame();
      const viewer::Image shot = v.read_back_buffer();
      viewer::write_png(a.str("screenshot-at-exit"), shot);
      if (session) std::printf("%s\n", describe_picture(*session, shot).c_str());
    }
    return kExitOk;
  }

  if (!video.empty()) {
    VideoSettings vs;
    vs.path = video;
    vs.view = a.has("view") ? view : "chase";
    vs.fps = a.f("fps");
    char extra = 0;
    if (std::sscanf(a.str("size").c_str(), "%dx%d%c", &vs.width, &vs.height, &extra) != 2)
      throw Error("--size must be WxH, e.g. 1280x720 (got '" + a.str("size") + "')");
    vs.stride = a.i("stride");
    vs.yaw_deg = a.f("yaw");
    vs.pitch_deg = a.f("pitch");
    vs.auto_point_size = auto_point_size;
    return render_video(scene, opt, vs) ? kExitOk : kExitInterrupted;
  }
  viewer::Camera cam;
  if (view == "top") {
    viewer::TopDownSpec t;
    t.up = up;
    cam = viewer::top_down_camera(scene, t, width, height);
  } else if (view == "chase") {
    viewer::ChaseSpec c;
    c.frame = size_t(frame);
    cam = viewer::chase_camera(scene, c, width, height);
  } else if (view == "orbit") {
    viewer::OrbitSpec o = viewer::orbit_fit(scene);
    if (a.has("orbit-frame")) {
      if (scene.trajectories.empty() || size_t(frame) >= scene.trajectories[0].count)
        throw Error("--orbit-frame: frame " + std::to_string(frame) + " is not in the trajectory");
      const double* p = scene.trajectories[0].positions + size_t(frame) * 3;
      o.target = {p[0], p[1], p[2]};
      o.distance = 4 * viewer::scene_unit(scene);
    }
    o.yaw_deg = a.f("yaw");
    o.pitch_deg = a.f("pitch");
    if (!a.str("distance").empty()) o.distance = a.f("distance");
    cam = viewer::orbit_camera(scene, o, width, height);
  } else {
    throw Error("--view must be top, chase or orbit, not '" + view + "'");
  }
  if (auto_point_size) opt.point_size = viewer::auto_point_size(scene, cam, expect_drawn);
  viewer::RenderStats stats;
  viewer::OffscreenTiming timing;
  const auto t_render = Clock::now();
  const double cpu_render0 = cpu_seconds();
  const viewer::Image img = viewer::render_offscreen(scene, cam, opt, &stats, &timing);
  const double render_s = since(t_render);
  const auto t_png = Clock::now();
  viewer::write_png(out, img);
  const double png_s = since(t_png);
  const double render_cpu = cpu_seconds() - cpu_render0;  // render + PNG
  std::printf("wrote %s (%dx%d, %zu of %zu points drawn%s, point size %g, lengths in %s)\n", out.c_str(), width,
              height, stats.points_drawn, stats.points_total,
              stats.points_drawn < stats.points_total ? ", level of detail" : "", opt.point_size,
              opt.metric ? "metres" : "units");
  if (session) std::printf("%s\n", describe_picture(*session, img).c_str());
  if (stats.lod)
    std::printf("level of detail: %zu of %zu nodes drawn, %zu of %zu points read from %s\n", stats.nodes_drawn,
                lod->nodes().size(), stats.points_cached, points_total, lod_dir.c_str());
  if (opt.edl) std::printf("eye-dome lighting: strength %g, radius %g px\n", opt.edl_strength, opt.edl_radius);
  if (a.has("bench"))
    std::printf("bench: wall: load/synthesize %.2f s, render %.2f s (upload %.2f, draw %.2f, readback %.2f), "
                "png %.2f s, total %.2f s; cpu: load/synthesize %.2f s, render+png %.2f s; peak RSS %.0f MiB%s\n",
                load_s, render_s, timing.upload_s, timing.draw_s, timing.readback_s, png_s, since(t_start),
                load_cpu, render_cpu, peak_rss_mib(),
                stats.lod ? (", nodes loaded " + std::to_string(stats.nodes_loaded)).c_str() : "");
  return kExitOk;
}

namespace {
int cmd_render(int argc, char** argv) { return render_or_view(argc, argv, false); }
}  // namespace

}  // namespace ffvo::cli

FFVO_COMMAND(render, "point cloud and trajectories -> PNG (offscreen, no display needed)", ffvo::cli::cmd_render);
