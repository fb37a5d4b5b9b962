#include "ffvo/postopt/postopt_config.h"

#include <cmath>
#include <cstdlib>

#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"

namespace ffvo::postopt {

const std::vector<FlagSpec>& postopt_flags() {
  static const std::vector<FlagSpec> f = {
      {"se3", "", "SE(3) chunk alignment (metric model) instead of Sim(3)"},
      {"align-on", "points", "chunk alignment from the shared frames' points or cameras (their poses)"},
      {"huber", "0.05", "Huber threshold on relative (depth-normalised) residuals"},
      {"conf-factor", "0.1", "keep pixels with confidence > factor x median"},
      {"pixel-stride", "1", "use every n-th pixel for alignment"},
      {"no-loops", "", "no loop closure"},
      {"loop-top-k", "5", "loop candidates per frame"},
      {"loop-min-sim", "0.85", "minimum cosine similarity of loop candidates"},
      {"loop-min-gap", "240", "minimum frame gap of a loop"},
      {"loop-nms", "25", "frames suppressed around an accepted loop"},
      {"loop-raw-features", "", "cosine of the raw features (default: each dimension standardised over the drive)"},
      {"loop-window", "10", "frames per loop end re-run through the network"},
      {"loop-min-cross", "0.6", "cross-end geometric consistency required"},
      {"loop-max-correction", "0.35", "max loop correction / path length between its ends"},
      {"reject-sigma", "6", "pose-graph loop edges above this normalised residual are rejected"},
      {"threads", "2", "Ceres threads"},
  };
  return f;
}

namespace {
double number(const std::function<std::string(const std::string&)>& get, const std::string& name, double lo, double hi) {
  std::string v = get(name);
  char* end = nullptr;
  double x = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(x) || x < lo || x > hi)
    throw Error("--" + name + ": '" + v + "' is not a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}
}  // namespace

PostoptOptions postopt_options_from(const std::function<std::string(const std::string&)>& get) {
  PostoptOptions o;
  o.align.with_scale = get("se3").empty();
  o.align.huber_rel = number(get, "huber", 1e-6, 10);
  const std::string on = get("align-on");
  if (on == "points") o.align.on = AlignOn::kPoints;
  else if (on == "cameras") o.align.on = AlignOn::kCameras;
  else throw Error("--align-on: '" + on + "' is not points or cameras");
  o.align.conf_factor = number(get, "conf-factor", 0, 1);
  o.align.pixel_stride = int(number(get, "pixel-stride", 1, 1e6));
  o.loops = get("no-loops").empty();
  o.detect.top_k = int(number(get, "loop-top-k", 1, 1000));
  o.detect.min_similarity = number(get, "loop-min-sim", -1, 1);
  o.detect.min_gap = int(number(get, "loop-min-gap", 1, 1e9));
  o.detect.nms_radius = int(number(get, "loop-nms", 0, 1e9));
  o.detect.standardize = get("loop-raw-features").empty();
  o.verify.window = int(number(get, "loop-window", 2, 1000));
  o.verify.min_cross_consistency = number(get, "loop-min-cross", 0, 1);
  o.verify.max_correction_rel = number(get, "loop-max-correction", 0, 1e6);
  o.graph.reject_sigma = number(get, "reject-sigma", 0.1, 1e6);
  o.graph.threads = int(number(get, "threads", 1, 256));
  return o;
}

void write_postopt_outputs(const std::string& dir, const Trajectory& poses, const PostoptReport& report,
                           const std::vector<Sim3>* T) {
  make_dirs(dir);
  write_kitti(dir + "/poses_kitti.txt", poses);
  if (T) {
    Json arr = Json::array();
    for (size_t k = 0; k < T->size(); ++k) {
      const Sim3& S = (*T)[k];
      Json j = Json::object();
      j["chunk"] = (unsigned long long)k;
      j["s"] = S.s;
      Json R = Json::array(), t = Json::array();
      for (int i = 0; i < 3; ++i) {
        Json row = Json::array();
        for (int c = 0; c < 3; ++c) row.push_back(S.R(i, c));
        R.push_back(row);
        t.push_back(S.t(i));
      }
      j["R"] = R;
      j["t"] = t;
      arr.push_back(j);
    }
    Json doc = Json::object();
    doc["about"] = "per chunk: world_point = s * R * chunk_point + t";
    doc["chunks"] = arr;
    write_file_atomic(dir + "/chunk_sim3.json", doc.dump(1) + "\n");
  }
  write_file_atomic(dir + "/report.json", report.to_json().dump(1) + "\n");
}

PostoptOptions default_postopt_options() {
  return postopt_options_from([](const std::string& name) -> std::string {
    for (const FlagSpec& f : postopt_flags())
      if (name == f.name) return f.def;
    return "";
  });
}

}  // namespace ffvo::postopt
