#include "inspect_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "ffvo/map/point_filter.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"
#include "ffvo/viewer/palette.h"
#include "ffvo/viewer/scene.h"

namespace ffvo::cli {

namespace {

constexpr std::array<uint8_t, 3> kLoopColour = kInspectLoopColour;
constexpr std::array<uint8_t, 3> kHighlight = kInspectHighlight;

void read_postopt(const std::string& path, RunInspection* run) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return;  // optional: without it the text says so and --worst refuses
  std::ostringstream ss;
  ss << f.rdbuf();
  const Json j = Json::parse(ss.str(), path);
  try {
    for (const Json& a : j.at("sequential_alignments").as_array()) {
      const long long k = a.at("chunk").as_int();
      if (k < 1 || size_t(k) >= run->chunks.size())
        throw Error("sequential alignment of chunk " + std::to_string(k) + ", but the run has " +
                    std::to_string(run->chunks.size()) + " chunks");
      ChunkAlignment& c = run->align[size_t(k)];
      c.present = true;
      c.rel_rmse = a.get_number("rel_rmse");
      c.inlier_fraction = a.get_number("inlier_fraction");
      c.scale = a.at("sim3").get_number("s");
    }
    for (const Json& l : j.at("loops").as_array()) {
      if (l.get_string("verdict") != "accepted") continue;
      const long long a = l.at("chunk_a").as_int(), b = l.at("chunk_b").as_int();
      if (a < 0 || b < 0 || size_t(a) >= run->chunks.size() || size_t(b) >= run->chunks.size())
        throw Error("accepted loop between chunks " + std::to_string(a) + " and " + std::to_string(b) +
                    ", but the run has " + std::to_string(run->chunks.size()) + " chunks");
      run->loops.emplace_back(size_t(a), size_t(b));
    }
  } catch (const Error& e) {
    throw file_error(path, e.what());
  }
  run->has_postopt = true;
}

// The camera at the point-map resolution: intrinsics.json's (input resolution, rescaled), else
// a 60-degree horizontal field of view (only the drawn frustum depends on it).
void read_camera(const std::string& path, RunInspection* run) {
  const exporter::RunFrames& rf = run->frames;
  run->fx = run->fy = rf.net_width / (2 * std::tan(30 * M_PI / 180));
  run->cx = rf.net_width / 2.0;
  run->cy = rf.net_height / 2.0;
  if (!exporter::path_exists(path)) return;
  const exporter::RunIntrinsics ri = exporter::read_run_intrinsics(path);
  if (ri.used.width <= 0 || ri.used.height <= 0) return;
  const double sx = double(rf.net_width) / ri.used.width, sy = double(rf.net_height) / ri.used.height;
  run->fx = ri.used.fx * sx, run->fy = ri.used.fy * sy;
  run->cx = (ri.used.cx + 0.5) * sx - 0.5, run->cy = (ri.used.cy + 0.5) * sy - 0.5;
}

viewer::Vec3 vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

RunInspection open_run(const std::string& dir) {
  RunInspection run;
  run.dir = dir;
  if (!exporter::path_exists(dir)) throw file_error(dir, "no such run folder");
  run.frames = exporter::read_run_frames(dir + "/run_frames.json");
  const std::string poses = dir + "/poses_kitti.txt";
  if (!exporter::path_exists(poses)) throw file_error(poses, "missing (an `ffvo run` folder has it)");
  run.poses = postopt::read_trajectory(poses, postopt::TrajectoryFormat::kKitti);
  if (run.poses.size() != run.frames.names.size())
    throw file_error(poses, "has " + std::to_string(run.poses.size()) + " poses but run_frames.json names " +
                                std::to_string(run.frames.names.size()) + " frames");
  const std::string chunks = dir + "/chunks";
  if (!exporter::path_exists(chunks + "/manifest.json"))
    throw file_error(chunks + "/manifest.json", "missing: the run folder has no chunk store");
  run.store = postopt::ChunkStore::open(chunks);  // checks every listed file exists with its size
  run.chunks = run.store.entries_of(postopt::ChunkKind::kSequential);
  if (run.chunks.empty()) throw file_error(chunks + "/manifest.json", "lists no sequential chunk");
  for (size_t k = 0; k < run.chunks.size(); ++k) {
    if (run.chunks[k]->id != int64_t(k))
      throw file_error(chunks + "/manifest.json", "sequential chunks are not numbered 0.." +
                                                      std::to_string(run.chunks.size() - 1));
    for (int64_t f : run.chunks[k]->frames)
      if (f < 0 || size_t(f) >= run.poses.size())
        throw file_error(chunks + "/manifest.json", "chunk " + std::to_string(k) + " lists frame " +
                                                        std::to_string(f) + ", past the run's " +
                                                        std::to_string(run.poses.size()) + " frames");
  }
  if (run.chunks.size() != run.frames.chunk_to_world.size())
    throw file_error(dir + "/run_frames.json", "has " + std::to_string(run.frames.chunk_to_world.size()) +
                                                   " chunk transforms but chunks/ holds " +
                                                   std::to_string(run.chunks.size()) + " chunks");
  run.align.assign(run.chunks.size(), ChunkAlignment{});
  read_postopt(dir + "/postopt.json", &run);
  read_camera(dir + "/intrinsics.json", &run);
  return run;
}

std::vector<size_t> parse_index_set(const std::string& spec, size_t n, const std::string& what) {
  auto number = [&](const std::string& s) -> size_t {
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || *end || v < 0) throw Error(what + " '" + spec + "': '" + s + "' is not an index");
    if (size_t(v) >= n)
      throw Error(what + " '" + spec + "': " + s + " is outside the run, which has 0.." + std::to_string(n - 1));
    return size_t(v);
  };
  std::set<size_t> out;
  const size_t colon = spec.find(':');
  if (colon != std::string::npos) {
    const size_t a = number(spec.substr(0, colon)), b = number(spec.substr(colon + 1));
    if (b < a) throw Error(what + " '" + spec + "': the range ends before it starts");
    for (size_t i = a; i <= b; ++i) out.insert(i);
  } else {
    std::stringstream ss(spec);
    std::string item;
    while (std::getline(ss, item, ',')) out.insert(number(item));
  }
  if (out.empty()) throw Error(what + " '" + spec + "': selects nothing");
  return {out.begin(), out.end()};
}

size_t worst_alignment(const RunInspection& run) {
  if (!run.has_postopt) throw file_error(run.dir + "/postopt.json", "missing: --worst needs the run's alignments");
  size_t worst = 0;
  double score = -1;
  for (size_t k = 1; k < run.align.size(); ++k) {
    const ChunkAlignment& a = run.align[k];
    if (!a.present) continue;
    const double s = a.rel_rmse / std::max(1e-6, a.inlier_fraction);
    if (s > score) score = s, worst = k;
  }
  if (worst == 0) throw file_error(run.dir + "/postopt.json", "records no sequential alignment (a one-chunk run)");
  return worst;
}

void InspectScene::build(const RunInspection& run, const InspectSelection& sel) {
  if (sel.chunks.empty()) throw Error("inspect: no chunk selected");
  const exporter::RunFrames& rf = run.frames;
  const std::set<size_t> frame_set(sel.frames.begin(), sel.frames.end());
  auto frame_shown = [&](int64_t f) { return frame_set.empty() || frame_set.count(size_t(f)); };

  // The budget: every `stride`-th pixel of every shown frame, known before reading a chunk.
  const size_t pixels = size_t(rf.net_width) * size_t(rf.net_height);
  pixels_total_ = 0;
  std::vector<size_t> shown_frames;
  for (size_t k : sel.chunks)
    for (int64_t f : run.chunks[k]->frames)
      if (frame_shown(f)) pixels_total_ += pixels, shown_frames.push_back(size_t(f));
  if (pixels_total_ == 0) throw Error("inspect: the selected frames are in none of the selected chunks");
  std::sort(shown_frames.begin(), shown_frames.end());
  const size_t stride = sel.budget && pixels_total_ > sel.budget ? (pixels_total_ + sel.budget - 1) / sel.budget : 1;
  image_frame_ = sel.image_frame >= 0 ? size_t(sel.image_frame) : shown_frames[shown_frames.size() / 2];
  if (!std::binary_search(shown_frames.begin(), shown_frames.end(), image_frame_))
    throw Error("inspect: --frame " + std::to_string(image_frame_) + " is not among the shown frames (" +
                std::to_string(shown_frames.front()) + ".." + std::to_string(shown_frames.back()) + ")");

  xyz_.clear(), conf_.clear(), rgb_.clear(), image_.clear(), frame_.clear(), chunk_.clear();
  const size_t reserve = pixels_total_ / stride + 1;
  xyz_.reserve(reserve * 3), conf_.reserve(reserve), rgb_.reserve(reserve * 3);
  frame_.reserve(reserve), chunk_.reserve(reserve);
  map::FilterOptions filt;
  filt.conf_threshold = sel.conf_threshold;
  filt.edge_filter = sel.edge_filter;
  viewer::Scene s;
  bool image_done = false;
  for (size_t k : sel.chunks) {  // one chunk in memory at a time
    if (std::none_of(run.chunks[k]->frames.begin(), run.chunks[k]->frames.end(), frame_shown)) continue;
    const postopt::ChunkData c = run.store.read(*run.chunks[k], postopt::kChunkAll);
    const std::string file = run.store.dir() + "/" + run.chunks[k]->file;
    if (c.width != rf.net_width || c.height != rf.net_height)
      throw file_error(file, "point maps are " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                                 ", run_frames.json says " + std::to_string(rf.net_width) + "x" +
                                 std::to_string(rf.net_height));
    const postopt::Sim3& S = rf.chunk_to_world[k];
    for (size_t slot = 0; slot < c.n_frames(); ++slot) {
      const int64_t f = c.frames[slot];
      if (!frame_shown(f)) continue;
      map::PointMapView v;
      v.width = c.width;
      v.height = c.height;
      v.local_points = c.points.data() + slot * c.pixels() * 3;
      v.conf_logits = c.conf_logits.data() + slot * c.pixels();
      const std::vector<uint8_t> keep = map::keep_mask(v, filt);
      const Eigen::Isometry3d& pose = c.poses[slot];
      // Offsetting the start by frame spreads the thinned pixels over the image across frames.
      for (size_t p = size_t(f) % stride; p < c.pixels(); p += stride) {
        if (!keep[p]) continue;
        const float* l = v.local_points + p * 3;
        const Eigen::Vector3d X = S * (pose * Eigen::Vector3d(l[0], l[1], l[2]));
        xyz_.insert(xyz_.end(), {float(X.x()), float(X.y()), float(X.z())});
        if (!c.colors.empty()) {
          const uint8_t* q = c.colors.data() + (slot * c.pixels() + p) * 3;
          rgb_.insert(rgb_.end(), {q[0], q[1], q[2]});
        } else {
          rgb_.insert(rgb_.end(), {180, 180, 180});
        }
        conf_.push_back(map::sigmoid(v.conf_logits[p]));
        frame_.push_back(int32_t(f));
        chunk_.push_back(int32_t(k));
      }
      if (!image_done && size_t(f) == image_frame_ && !c.colors.empty()) {
        // The network input frame in its frustum: the image plane at a quarter of the frame's
        // median depth, so it sits in front of the surfaces it shows.
        image_done = true;
        image_.assign(c.colors.begin() + long(slot * c.pixels() * 3), c.colors.begin() + long((slot + 1) * c.pixels() * 3));
        std::vector<float> z;
        for (size_t p = 0; p < c.pixels(); p += 7)
          if (keep[p]) z.push_back(v.local_points[p * 3 + 2]);
        double depth = 1;
        if (!z.empty()) {
          std::nth_element(z.begin(), z.begin() + long(z.size() / 2), z.end());
          depth = 0.25 * z[z.size() / 2];
        }
        const double u[4] = {-0.5, c.width - 0.5, c.width - 0.5, -0.5}, w[4] = {-0.5, -0.5, c.height - 0.5, c.height - 0.5};
        const Eigen::Vector3d o = S * pose.translation();
        for (int i = 0; i < 4; ++i) {
          const Eigen::Vector3d local((u[i] - run.cx) / run.fx * depth, (w[i] - run.cy) / run.fy * depth, depth);
          s.image.corners[size_t(i)] = vec(S * (pose * local));
        }
        for (int i = 0; i < 4; ++i) {
          s.segments.push_back({vec(o), s.image.corners[size_t(i)], kHighlight});
          s.segments.push_back({s.image.corners[size_t(i)], s.image.corners[size_t((i + 1) % 4)], kHighlight});
        }
        s.image.width = c.width;
        s.image.height = c.height;
        s.image.label = "FRAME " + std::to_string(f) + " (CHUNK " + std::to_string(k) + ")";
      }
    }
  }
  if (image_done) s.image.rgb = image_.data();

  s.points.count = conf_.size();
  if (s.points.count) {
    s.points.xyz = xyz_.data();
    s.points.rgb = rgb_.data();
    s.points.confidence = conf_.data();
    s.points.frame = frame_.data();
    s.points.chunk = chunk_.data();
  }

  // The final poses of the shown stretch of the drive (the views frame it with the points;
  // the chase / follow cameras index it from first_frame()).
  traj_pos_.clear(), traj_rot_.clear();
  first_frame_ = shown_frames.front();
  for (size_t f = shown_frames.front(); f <= shown_frames.back(); ++f) {
    const Eigen::Isometry3d& p = run.poses.poses[f];
    traj_pos_.insert(traj_pos_.end(), {p.translation().x(), p.translation().y(), p.translation().z()});
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) traj_rot_.push_back(p.linear()(i, j));
  }
  viewer::TrajectoryView t;
  t.count = shown_frames.back() - shown_frames.front() + 1;
  t.positions = traj_pos_.data();
  t.rotations = traj_rot_.data();
  t.rgb = viewer::kEstimateColour;
  t.label = "ESTIMATE";
  s.trajectories.push_back(t);
  s.up = viewer::up_from_rotations(t, {0, 0, 1});

  // Loop edges between chunk centres (the mean of their frames' final camera centres).
  auto centre = [&](size_t k) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int64_t f : run.chunks[k]->frames) sum += run.poses.poses[size_t(f)].translation();
    return vec(sum / double(run.chunks[k]->frames.size()));
  };
  for (const auto& l : run.loops) s.segments.push_back({centre(l.first), centre(l.second), kLoopColour});

  // Text: the run, the selection, then one line per shown chunk in its palette colour.
  const std::array<uint8_t, 3> white{{235, 235, 235}};
  char buf[160];
  std::snprintf(buf, sizeof buf, "%zu OF %zu CHUNKS, CONF ABOVE %.3g", sel.chunks.size(), run.chunks.size(),
                sel.conf_threshold);
  s.notes.push_back({buf, white});
  if (stride > 1) s.notes.push_back({"BUDGET: EVERY " + std::to_string(stride) + " PIXELS", {{255, 210, 90}}});
  if (sel.worst >= 1) {
    const ChunkAlignment& a = run.align[size_t(sel.worst)];
    s.notes.push_back({"WORST ALIGNMENT: CHUNKS " + std::to_string(sel.worst - 1) + "-" + std::to_string(sel.worst) +
                           fmt(" RMSE %.4f INLIERS %.1f%%", a.rel_rmse, 100 * a.inlier_fraction),
                       {{255, 90, 90}}});
  }
  if (!run.loops.empty()) {
    std::string l = "LOOPS:";
    for (const auto& p : run.loops) l += " " + std::to_string(p.first) + "-" + std::to_string(p.second);
    s.notes.push_back({l, kLoopColour});
  }
  if (!run.has_postopt) s.notes.push_back({"NO POSTOPT.JSON: NO ALIGNMENT FIGURES", {{255, 90, 90}}});
  s.notes.push_back({"CHUNK   SCALE  INLIERS  REL RMSE", white});
  for (size_t k : sel.chunks) {
    const ChunkAlignment& a = run.align[k];
    std::snprintf(buf, sizeof buf, "%5zu", k);
    std::string line = buf;
    if (a.present)
      line += fmt("  %6.4f   %5.1f%%    %.4f", a.scale, 100 * a.inlier_fraction, a.rel_rmse);
    else
      line += k == 0 ? "  FIRST: THE WORLD GAUGE" : "  NOT ALIGNED";
    s.notes.push_back({line, viewer::palette_colour(k)});
  }
  scene_ = s;
}

}  // namespace ffvo::cli
