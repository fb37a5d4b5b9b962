#include "ffvo/synth/sequence.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <string>
#include <system_error>

#include "ffvo/model/image_io.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/synth/city.h"
#include "ffvo/synth/revisits.h"
#include "ffvo/synth/scene_renderer.h"
#include "ffvo/synth/trajectory.h"
#include "ffvo/viewer/offscreen_context.h"

namespace ffvo::synth {

namespace fs = std::filesystem;

void validate(const SequenceOptions& o) {
  if (o.out.empty()) throw Error("synth: no output folder given (--out)");
  if (o.width < 16 || o.height < 16 || o.width > 4096 || o.height > 4096)
    throw Error("synth: image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " is out of range (16..4096 each way)");
  if (o.frames < 1 || o.frames > 1000000) throw Error("synth: frame count must be 1..1000000");
  if (!(o.fps > 0.5 && o.fps <= 120)) throw Error("synth: fps must be in (0.5, 120]");
  if (!(o.hfov_deg >= 20 && o.hfov_deg <= 140)) throw Error("synth: horizontal field of view must be 20..140 degrees");
  if (o.supersample < 1 || o.supersample > 7 || o.supersample % 2 == 0)
    throw Error("synth: supersampling factor must be 1, 3, 5 or 7");
  if (long(o.width) * o.supersample > 8192 || long(o.height) * o.supersample > 8192)
    throw Error("synth: image size times supersampling factor exceeds 8192 pixels");
  if (!(o.max_depth > 1 && o.max_depth * 256 <= 65535))
    throw Error("synth: maximum depth must be in (1, 255.99] metres (16-bit depth in 1/256 m)");
}

uint64_t stream_seed(uint64_t seed, Split split) {
  return hash_ints(seed, split == Split::kTrain ? 0x7a41e5u : 0x7e5710u, 0x5e9u);
}

namespace {

std::string frame_name(int k) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d.png", k);
  return b;
}

bool is_sequence(const std::string& dir) { return fs::exists(fs::path(dir) / "synth.txt"); }

void check_target(const SequenceOptions& o) {
  std::error_code ec;
  if (fs::exists(o.out, ec) && !(o.overwrite && is_sequence(o.out)))
    throw file_error(o.out, o.overwrite ? "exists and is not a synth sequence; not replacing it"
                                        : "already exists (--overwrite replaces a synth sequence)");
}

void write_frame(const std::string& dir, int k, const FrameImage& f, double max_depth) {
  const size_t n = size_t(f.width) * size_t(f.height);
  std::vector<uint16_t> depth(n);
  std::vector<uint8_t> sky(n);
  for (size_t i = 0; i < n; ++i) {
    const float z = f.z[i];
    sky[i] = z == 0.0f ? 255 : 0;
    depth[i] = (z > 0.0f && z <= max_depth) ? uint16_t(std::min(65535L, std::lround(double(z) * 256.0))) : 0;
  }
  const std::string name = frame_name(k);
  // Fast compression: frames are written as fast as they render.
  using model::PngCompression;
  model::write_png_rgb8(dir + "/image_2/" + name, f.width, f.height, f.rgb.data(), PngCompression::Fast);
  model::write_png_grey16(dir + "/depth/" + name, f.width, f.height, depth.data(), PngCompression::Fast);
  model::write_png_grey8(dir + "/sky/" + name, f.width, f.height, sky.data(), PngCompression::Fast);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string calib_text(const Intrinsics& k) {
  std::string row;
  for (double v : {k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0})
    row += " " + fmt("%.12e", v);
  std::string s;
  for (int c = 0; c < 4; ++c) s += "P" + std::to_string(c) + ":" + row + "\n";
  return s;
}

std::string poses_text(const Trajectory& tr) {
  const Pose& p0 = tr.poses.front();
  std::string s;
  for (const Pose& p : tr.poses) {
    Eigen::Matrix3d R = p0.R.transpose() * p.R;
    Eigen::Vector3d t = p0.R.transpose() * (p.t - p0.t);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) s += fmt("%.9e", R(r, c)) + " ";
      s += fmt("%.9e", t[r]) + (r < 2 ? " " : "\n");
    }
  }
  return s;
}

}  // namespace

SequenceStats generate_sequence(gl::OffscreenContext& ctx, const SequenceOptions& o, const Progress& progress) {
  validate(o);
  check_target(o);
  const auto t_start = std::chrono::steady_clock::now();
  const uint64_t seed = stream_seed(o.seed, o.split);
  Rng rng(seed);
  CityLayout city = make_layout(seed, o.split);
  RouteKind kind = o.route;
  if (!o.route_given) {
    double u = rng.uniform();
    kind = u < 0.5 ? RouteKind::kCity : (u < 0.75 ? RouteKind::kLoop : RouteKind::kStraight);
  }
  apply_route_city(kind, &city);  // the evaluation routes only
  Rng route_rng = rng.fork(1), path_rng = rng.fork(2), traj_rng = rng.fork(3);
  const auto nodes = plan_route(kind, city, required_path_length(o.frames, o.fps), route_rng);
  const CarPath path = build_car_path(city, nodes, path_rng);
  const Trajectory tr = make_trajectory(path, city, o.frames, o.fps, traj_rng, route_drive_style(kind));

  int i0 = 0, i1 = 0, j0 = 0, j1 = 0;
  for (const auto& n : nodes) {
    i0 = std::min(i0, n.x()), i1 = std::max(i1, n.x());
    j0 = std::min(j0, n.y()), j1 = std::max(j1, n.y());
  }
  const int margin = 2;  // two blocks of city beyond the route on every side
  const TextureSet textures = make_textures(seed, o.split);
  WorldMesh world(city.warp, textures);
  build_city(city, i0 - margin, i1 + margin, j0 - margin, j1 + margin, &world);

  const Intrinsics k = intrinsics_from_hfov(o.width, o.height, o.hfov_deg);
  ctx.make_current();
  SceneRenderer renderer(ctx.gl(), k, o.supersample, world, textures, make_atmosphere(seed, o.split));

  const std::string dir = o.out + ".partial";
  std::error_code ec;
  fs::remove_all(dir, ec);  // a stale partial folder from an interrupted run is ours to replace
  for (const char* sub : {"image_2", "depth", "sky"}) make_dirs(dir + "/" + sub);

  SequenceStats st;
  st.triangles = world.triangle_count();
  st.path_length_m = path.length();
  st.route = kind;
  // PNG encoding and writing of frame k overlaps rendering of frame k + 1.
  std::future<void> pending;
  FrameImage frame;
  RevisitRecorder revisits(k, RevisitOptions());
  double render_s = 0;
  for (int f = 0; f < o.frames; ++f) {
    auto t0 = std::chrono::steady_clock::now();
    renderer.render(tr.poses[size_t(f)], &frame);
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    revisits.add_frame(tr.poses[size_t(f)], frame.z);
    if (pending.valid()) pending.get();
    pending = std::async(std::launch::async, [dir, f, img = frame, max_depth = o.max_depth] {
      write_frame(dir, f, img, max_depth);
    });
    if (progress) progress(f + 1, o.frames);
  }
  if (pending.valid()) pending.get();

  write_file_atomic(dir + "/calib.txt", calib_text(k));
  write_file_atomic(dir + "/poses.txt", poses_text(tr));
  std::string times;
  for (double t : tr.times) times += fmt("%.6e", t) + "\n";
  write_file_atomic(dir + "/times.txt", times);
  write_file_atomic(dir + "/revisits.txt", revisits_text(revisits, revisits.pairs()));
  std::string info;
  info += "generator = ffvo_synth 1\n";
  info += "seed = " + std::to_string(o.seed) + "\n";
  info += std::string("split = ") + (o.split == Split::kTrain ? "train" : "test") + "\n";
  info += "stream_seed = " + std::to_string(seed) + "\n";
  info += std::string("route = ") + route_kind_name(kind) + "\n";
  info += "frames = " + std::to_string(o.frames) + "\n";
  info += "width = " + std::to_string(o.width) + "\nheight = " + std::to_string(o.height) + "\n";
  info += "fps = " + fmt("%.6g", o.fps) + "\nhfov_deg = " + fmt("%.6g", o.hfov_deg) + "\n";
  info += "fx = " + fmt("%.12g", k.fx) + "\nfy = " + fmt("%.12g", k.fy) + "\n";
  info += "cx = " + fmt("%.12g", k.cx) + "\ncy = " + fmt("%.12g", k.cy) + "\n";
  info += "supersample = " + std::to_string(o.supersample) + "\n";
  info += "depth_scale = 256\nmax_depth_m = " + fmt("%.6g", o.max_depth) + "\n";
  info += "lanes_per_direction = " + std::to_string(city.lanes) + "\n";
  info += "path_length_m = " + fmt("%.3f", path.length()) + "\n";
  info += "triangles = " + std::to_string(world.triangle_count()) + "\n";
  write_file_atomic(dir + "/synth.txt", info);

  check_target(o);
  if (fs::exists(o.out)) fs::remove_all(o.out);  // check_target allowed it: an old synth sequence
  fs::rename(dir, o.out, ec);
  if (ec) throw file_error(o.out, "cannot move the finished sequence into place: " + ec.message());
  st.seconds_render = render_s;
  st.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return st;
}

void generate_batch(gl::OffscreenContext& ctx, const SequenceOptions& o, int count,
                    const std::function<void(int, int, int, int)>& progress) {
  if (count < 1 || count > 100000) throw Error("synth: batch count must be 1..100000");
  make_dirs(o.out);
  static const RouteKind cycle[3] = {RouteKind::kCity, RouteKind::kLoop, RouteKind::kStraight};
  std::string list;
  for (int i = 0; i < count; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "seq_%03d", i);
    SequenceOptions s = o;
    s.out = o.out + "/" + name;
    s.seed = o.seed + uint64_t(i);
    if (!o.route_given) {
      s.route_given = true;
      s.route = cycle[i % 3];
    }
    list += std::string(name) + "\n";
    if (is_sequence(s.out) && !o.overwrite) continue;  // finished by an earlier run
    generate_sequence(ctx, s, [&](int done, int total) {
      if (progress) progress(i, count, done, total);
    });
  }
  write_file_atomic(o.out + "/sequences.txt", list);
}

}  // namespace ffvo::synth
