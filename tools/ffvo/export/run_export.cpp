#include "run_export.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ffvo/map/point_filter.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"

namespace ffvo::exporter {

bool path_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::string real_path(const std::string& p) {
  char* r = ::realpath(p.c_str(), nullptr);
  if (!r) return p;
  std::string s(r);
  std::free(r);
  return s;
}

void check_export_target(const std::string& run_dir, const std::string& out_dir) {
  if (path_exists(out_dir + "/manifest.json") && real_path(out_dir) != real_path(run_dir))
    throw file_error(out_dir, "holds another run (manifest.json); export into an empty folder or the run's own");
}

namespace {

std::string read_text(const std::string& path, const std::string& why) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw file_error(path, "cannot open (" + why + ")");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

bool exists(const std::string& p) { return path_exists(p); }

void remove_tree(const std::string& dir) {
  // Only our own export folders: the three models' files, the marker, then the folder.
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin", "cameras.txt", "images.txt", "points3D.txt",
                        "ffvo_source.txt"})
    ::unlink((dir + "/" + f).c_str());
  ::rmdir(dir.c_str());
}

Json sim3_json(const postopt::Sim3& S) {
  Json j = Json::object();
  j["s"] = S.s;
  Json R = Json::array(), t = Json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.push_back(S.R(r, c));
  for (int r = 0; r < 3; ++r) t.push_back(S.t[r]);
  j["R"] = R;
  j["t"] = t;
  return j;
}

postopt::Sim3 sim3_from_json(const Json& j, const std::string& what) {
  postopt::Sim3 S;
  S.s = j.get_number("s");
  const Json& R = j.at("R");
  const Json& t = j.at("t");
  if (R.size() != 9 || t.size() != 3) throw Error(what + ": R needs 9 and t 3 numbers");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) S.R(r, c) = R[size_t(r * 3 + c)].as_number();
  for (int r = 0; r < 3; ++r) S.t[r] = t[size_t(r)].as_number();
  if (!S.all_finite() || !(S.s > 0)) throw Error(what + ": not a finite similarity with positive scale");
  return S;
}

}  // namespace

Json run_frames_json(const RunFrames& f) {
  Json j = Json::object();
  j["format"] = "ffvo-run-frames";
  j["version"] = 1;
  j["image_dir"] = f.image_dir;
  j["input_size"] = Json::array();
  j["input_size"].push_back(f.input_width);
  j["input_size"].push_back(f.input_height);
  j["network_size"] = Json::array();
  j["network_size"].push_back(f.net_width);
  j["network_size"].push_back(f.net_height);
  j["conf_threshold"] = f.conf_threshold;
  j["units"] = f.metric ? "metres" : "arbitrary";
  Json names = Json::array();
  for (const auto& n : f.names) names.push_back(n);
  j["frames"] = names;
  Json c = Json::array();
  for (const auto& S : f.chunk_to_world) c.push_back(sim3_json(S));
  j["chunk_to_world"] = c;
  return j;
}

RunFrames read_run_frames(const std::string& path) {
  Json j = Json::parse(read_text(path, "an `ffvo run` folder has it; older runs must be re-run"), path);
  RunFrames f;
  try {
    if (j.get_string("format") != "ffvo-run-frames") throw Error("format is not ffvo-run-frames");
    f.image_dir = j.get_string("image_dir");
    f.input_width = int(j.at("input_size")[0].as_int());
    f.input_height = int(j.at("input_size")[1].as_int());
    f.net_width = int(j.at("network_size")[0].as_int());
    f.net_height = int(j.at("network_size")[1].as_int());
    f.conf_threshold = j.get_number("conf_threshold");
    f.metric = j.get_string("units") == "metres";
    for (const auto& n : j.at("frames").as_array()) f.names.push_back(n.as_string());
    size_t k = 0;
    for (const auto& s : j.at("chunk_to_world").as_array())
      f.chunk_to_world.push_back(sim3_from_json(s, "chunk_to_world[" + std::to_string(k++) + "]"));
  } catch (const Error& e) {
    throw file_error(path, e.what());
  }
  if (f.input_width <= 0 || f.input_height <= 0 || f.net_width <= 0 || f.net_height <= 0)
    throw file_error(path, "image sizes must be positive");
  return f;
}

std::vector<size_t> frame_home_chunk(const postopt::ChunkStore& store, size_t n_frames) {
  auto seq = store.entries_of(postopt::ChunkKind::kSequential);
  std::vector<size_t> home(n_frames, size_t(-1));
  std::vector<double> best(n_frames, 1e300);
  for (size_t k = 0; k < seq.size(); ++k) {
    double centre = 0.5 * double(seq[k]->frames.front() + seq[k]->frames.back());
    for (int64_t f : seq[k]->frames) {
      if (f < 0 || size_t(f) >= n_frames) throw Error(store.dir() + ": chunk frame " + std::to_string(f) + " out of range");
      double d = std::abs(double(f) - centre);
      if (d < best[size_t(f)]) {  // strict: the earlier chunk keeps a tie, as fusion does
        best[size_t(f)] = d;
        home[size_t(f)] = k;
      }
    }
  }
  for (size_t f = 0; f < n_frames; ++f)
    if (home[f] == size_t(-1)) throw Error(store.dir() + ": no chunk holds frame " + std::to_string(f));
  return home;
}

ChunkAnalysis analyse_chunks(const postopt::ChunkStore& store, const FocalOptions& focal, const GroundOptions* ground) {
  ChunkAnalysis a;
  for (const auto* e : store.entries_of(postopt::ChunkKind::kSequential)) {
    postopt::ChunkData c = store.read(*e, postopt::kChunkPoints | postopt::kChunkConf);
    PointMapsView v;
    v.points = c.points.data();
    v.conf_logits = c.conf_logits.data();
    v.frames = c.n_frames();
    v.width = c.width;
    v.height = c.height;
    a.focal.push_back(estimate_focal(v, focal));
    if (ground) a.heights.push_back(chunk_camera_height(v, *ground));
  }
  return a;
}

RunIntrinsics make_run_intrinsics(const std::vector<FocalEstimate>& chunks, int input_w, int input_h,
                                  const Intrinsics* given, const std::string& given_from) {
  RunIntrinsics r;
  r.chunks = chunks;
  bool any = false;
  for (const auto& c : chunks) any = any || c.ok;
  if (any) r.estimated = rescale(combine_focal(chunks), input_w, input_h);
  if (given) {
    r.used = *given;
    r.given = true;
    r.given_from = given_from;
  } else {
    r.used = r.estimated;  // width 0 when no chunk gave an estimate: exports then need --intrinsics
  }
  return r;
}

Json run_intrinsics_json(const RunIntrinsics& r) {
  Json j = Json::object();
  j["format"] = "ffvo-intrinsics";
  j["version"] = 1;
  j["convention"] = "pinhole, OpenCV/KITTI pixel coordinates (pixel centres at integers); COLMAP's cx, cy are these + 0.5";
  j["source"] = r.given ? "given" : r.used.width > 0 ? "estimated" : "unavailable";
  if (r.given) j["given_from"] = r.given_from;
  j["camera"] = r.used.width > 0 ? intrinsics_json(r.used) : Json();
  if (r.estimated.width > 0) j["estimated"] = intrinsics_json(r.estimated);
  Json per = Json::array();
  for (size_t k = 0; k < r.chunks.size(); ++k) {
    const auto& c = r.chunks[k];
    Json e = Json::object();
    e["chunk"] = (unsigned long long)k;
    e["usable"] = c.ok;
    e["points"] = (unsigned long long)c.points;
    if (c.ok) {
      e["inlier_fraction"] = c.inlier_fraction;
      e["rms_px_network"] = c.rms_px;
      e["network"] = intrinsics_json(c.k);
      if (r.used.width > 0) e["input"] = intrinsics_json(rescale(c.k, r.used.width, r.used.height));
    }
    per.push_back(e);
  }
  j["chunks"] = per;
  return j;
}

RunIntrinsics read_run_intrinsics(const std::string& path) {
  Json j = Json::parse(read_text(path, "written by `ffvo run`"), path);
  RunIntrinsics r;
  try {
    if (j.get_string("source") == "unavailable")
      throw Error("the run could not estimate the intrinsics (no chunk had enough confident points); give --intrinsics");
    r.used = intrinsics_from_json(j.at("camera"), "camera");
    r.given = j.get_string("source") == "given";
    for (const auto& e : j.at("chunks").as_array()) {
      FocalEstimate f;
      f.ok = e.get_bool("usable");
      if (f.ok) {
        // Per-chunk cameras are exported at the input resolution; keep those.
        f.k = intrinsics_from_json(e.at("input"), "chunk " + std::to_string(r.chunks.size()));
      }
      r.chunks.push_back(f);
    }
  } catch (const Error& e) {
    throw file_error(path, e.what());
  }
  return r;
}

ColmapModel build_colmap_model(const std::string& run_dir, const ColmapExportOptions& opt, const Intrinsics* given) {
  if (opt.point_stride < 1) throw Error("--point-stride: must be at least 1");
  RunFrames rf = read_run_frames(run_dir + "/run_frames.json");
  postopt::Trajectory poses = postopt::read_trajectory(run_dir + "/poses_kitti.txt", postopt::TrajectoryFormat::kKitti);
  if (poses.size() != rf.names.size())
    throw file_error(run_dir + "/poses_kitti.txt", "has " + std::to_string(poses.size()) + " poses but run_frames.json names " +
                                                       std::to_string(rf.names.size()) + " frames");
  postopt::ChunkStore store = postopt::ChunkStore::open(run_dir + "/chunks");
  auto seq = store.entries_of(postopt::ChunkKind::kSequential);
  if (seq.size() != rf.chunk_to_world.size())
    throw file_error(run_dir + "/run_frames.json", "lists " + std::to_string(rf.chunk_to_world.size()) +
                                                       " chunk transforms but chunks/ has " + std::to_string(seq.size()));
  RunIntrinsics ri;
  if (given) {
    ri.used = *given;
    ri.given = true;
  } else {
    ri = read_run_intrinsics(run_dir + "/intrinsics.json");
  }
  if (ri.used.width != rf.input_width || ri.used.height != rf.input_height)
    throw Error("intrinsics are for " + std::to_string(ri.used.width) + "x" + std::to_string(ri.used.height) +
                " frames but the run's frames are " + std::to_string(rf.input_width) + "x" + std::to_string(rf.input_height));

  ColmapModel m;
  auto add_camera = [&](uint32_t id, const Intrinsics& k) {
    ColmapCamera c;
    c.id = id;
    c.model = ColmapCameraModel::kPinhole;
    c.width = uint64_t(k.width);
    c.height = uint64_t(k.height);
    c.params = {k.fx, k.fy, k.cx + 0.5, k.cy + 0.5};  // COLMAP: pixel centres at +0.5
    m.cameras.push_back(c);
  };
  const bool per_chunk = opt.per_chunk_cameras && !ri.given;
  std::vector<Intrinsics> cam_of_chunk(seq.size(), ri.used);
  if (per_chunk) {
    if (ri.chunks.size() != seq.size())
      throw file_error(run_dir + "/intrinsics.json", "has " + std::to_string(ri.chunks.size()) + " chunk estimates for " +
                                                         std::to_string(seq.size()) + " chunks");
    for (size_t k = 0; k < seq.size(); ++k) {
      if (ri.chunks[k].ok) cam_of_chunk[k] = ri.chunks[k].k;  // unusable chunks take the drive's value
      add_camera(uint32_t(k + 1), cam_of_chunk[k]);
    }
  } else {
    add_camera(1, ri.used);
  }

  const size_t n = rf.names.size();
  std::vector<size_t> home = frame_home_chunk(store, n);
  m.images.resize(n);
  std::vector<Eigen::Matrix3d> R_cw(n);
  std::vector<Eigen::Vector3d> t_cw(n);
  for (size_t f = 0; f < n; ++f) {
    const Eigen::Isometry3d& c2w = poses.poses[f];
    R_cw[f] = c2w.linear().transpose();
    t_cw[f] = -R_cw[f] * c2w.translation();
    auto& im = m.images[f];
    im.id = uint32_t(f + 1);
    im.q_cw = Eigen::Quaterniond(R_cw[f]).normalized();
    im.t_cw = t_cw[f];
    im.camera_id = per_chunk ? uint32_t(home[f] + 1) : 1;
    im.name = rf.names[f];
  }

  // Points: a regular grid of point-map pixels of each frame, from the frame's home chunk,
  // kept by the run's confidence threshold and the edge filter, moved into the world by the
  // chunk's final Sim(3). Its one observation is the pixel it was predicted at, at the input
  // resolution in COLMAP's pixel convention; its error is the reprojection error through the
  // exported pose and camera.
  map::FilterOptions filt;
  filt.conf_threshold = float(rf.conf_threshold);
  filt.edge_filter = opt.edge_filter;
  uint64_t next_id = 1;
  for (size_t k = 0; k < seq.size(); ++k) {
    postopt::ChunkData c = store.read(*seq[k], postopt::kChunkAll);
    if (c.width != rf.net_width || c.height != rf.net_height)
      throw Error(store.dir() + ": chunk " + std::to_string(k) + " point maps are " + std::to_string(c.width) + "x" +
                  std::to_string(c.height) + ", run_frames.json says " + std::to_string(rf.net_width) + "x" +
                  std::to_string(rf.net_height));
    const double sx = double(rf.input_width) / c.width, sy = double(rf.input_height) / c.height;
    const Intrinsics& K = cam_of_chunk[k];
    const postopt::Sim3& S = rf.chunk_to_world[k];
    for (size_t slot = 0; slot < c.n_frames(); ++slot) {
      size_t f = size_t(c.frames[slot]);
      if (home[f] != k) continue;
      map::PointMapView v;
      v.width = c.width;
      v.height = c.height;
      v.local_points = c.points.data() + slot * c.pixels() * 3;
      v.conf_logits = c.conf_logits.data() + slot * c.pixels();
      std::vector<uint8_t> keep = map::keep_mask(v, filt);
      auto& im = m.images[f];
      const int s = opt.point_stride, off = s / 2;
      for (int y = off; y < c.height; y += s)
        for (int x = off; x < c.width; x += s) {
          size_t p = size_t(y) * size_t(c.width) + size_t(x);
          if (!keep[p]) continue;
          Eigen::Vector3d X = S * (c.poses[slot] * Eigen::Vector3d(v.local_points[3 * p], v.local_points[3 * p + 1],
                                                                  v.local_points[3 * p + 2]));
          ColmapPoint3D pt;
          pt.id = next_id++;
          pt.xyz = X;
          if (!c.colors.empty())
            for (int ch = 0; ch < 3; ++ch) pt.rgb[size_t(ch)] = c.colors[(slot * c.pixels() + p) * 3 + size_t(ch)];
          ColmapPoint2D obs;
          obs.xy = Eigen::Vector2d((x + 0.5) * sx, (y + 0.5) * sy);
          obs.point3d_id = pt.id;
          Eigen::Vector3d Xc = R_cw[f] * X + t_cw[f];
          if (Xc.z() > 0) {
            Eigen::Vector2d proj(K.fx * Xc.x() / Xc.z() + K.cx + 0.5, K.fy * Xc.y() / Xc.z() + K.cy + 0.5);
            pt.error = (proj - obs.xy).norm();
          } else {
            pt.error = 1e6;  // behind the exported camera: the pose and the point map disagree
          }
          pt.track.push_back({im.id, uint32_t(im.points2d.size())});
          im.points2d.push_back(obs);
          m.points.push_back(std::move(pt));
        }
    }
  }
  validate(m);
  return m;
}

std::string write_colmap_export(const ColmapModel& m, const std::string& run_dir, const std::string& out_dir,
                                bool text) {
  const std::string run_real = real_path(run_dir);
  check_export_target(run_dir, out_dir);
  const std::string sparse = out_dir + "/sparse", final_dir = sparse + "/0";
  const std::string marker = "ffvo export of " + run_real + "\n";
  if (exists(final_dir)) {
    std::string found;
    try {
      found = read_text(final_dir + "/ffvo_source.txt", "marker");
    } catch (const Error&) {
    }
    if (found != marker)
      throw file_error(final_dir, "holds a model that is not an export of " + run_real +
                                      " (ffvo_source.txt differs or is missing); remove it or choose another --out");
  }
  make_dirs(sparse);
  const std::string pid = std::to_string(::getpid());
  const std::string tmp = sparse + "/.0.tmp." + pid, old = sparse + "/.0.old." + pid;
  remove_tree(tmp);
  make_dirs(tmp);
  try {
    write_colmap_binary(m, tmp);
    if (text) write_colmap_text(m, tmp);
    write_file_atomic(tmp + "/ffvo_source.txt", marker);
  } catch (...) {
    remove_tree(tmp);
    throw;
  }
  // Swap in: an earlier export of this run moves aside first, so sparse/0 is always whole.
  bool had_old = exists(final_dir);
  if (had_old && ::rename(final_dir.c_str(), old.c_str()) != 0) {
    remove_tree(tmp);
    throw file_error(final_dir, "cannot move the earlier export aside");
  }
  if (::rename(tmp.c_str(), final_dir.c_str()) != 0) {
    if (had_old) ::rename(old.c_str(), final_dir.c_str());
    remove_tree(tmp);
    throw file_error(final_dir, "cannot rename the new model into place");
  }
  if (had_old) remove_tree(old);
  return final_dir;
}

}  // namespace ffvo::exporter
