// kitti-odom-eval's protocol in double precision, step for step (see the header for quirks).
#include "ffvo/postopt/kitti_odom_eval.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <Eigen/LU>

#include "ffvo/postopt/umeyama.h"
#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

constexpr double kLengths[8] = {100, 200, 300, 400, 500, 600, 700, 800};

double rot_err(const Eigen::Matrix4d& e) {
  double d = 0.5 * (e(0, 0) + e(1, 1) + e(2, 2) - 1.0);
  return std::acos(std::max(std::min(d, 1.0), -1.0));
}
double trans_err(const Eigen::Matrix4d& e) { return e.topRightCorner<3, 1>().norm(); }

}  // namespace

IndexedPoses read_kitti_indexed(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw file_error(path, "cannot open trajectory file");
  IndexedPoses out;
  std::string line;
  int line_no = 0;
  int64_t count = 0;
  while (std::getline(in, line)) {
    ++line_no;
    auto fail = [&](const std::string& m) { return file_error(path + ":" + std::to_string(line_no), m); };
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream ss(line);
    std::vector<double> v;
    std::string tok;
    while (ss >> tok) {
      char* end = nullptr;
      double x = std::strtod(tok.c_str(), &end);
      if (end != tok.c_str() + tok.size()) throw fail("not a number: '" + tok + "'");
      if (!std::isfinite(x)) throw fail("not finite: '" + tok + "'");
      v.push_back(x);
    }
    if (v.size() != 12 && v.size() != 13)
      throw fail("expected 12 numbers (or a frame index and 12), found " + std::to_string(v.size()));
    const bool with_idx = v.size() == 13;
    int64_t idx = count;
    if (with_idx) {
      if (v[0] != std::floor(v[0]) || v[0] < 0) throw fail("frame index must be a non-negative integer");
      idx = int64_t(v[0]);
    }
    Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) P(r, c) = v[size_t(r * 4 + c + (with_idx ? 1 : 0))];
    if (!out.poses.emplace(idx, P).second) throw fail("frame " + std::to_string(idx) + " listed twice");
    out.order.push_back(idx);
    ++count;
  }
  if (out.order.empty()) throw file_error(path, "no poses in trajectory file");
  return out;
}

OdomEvalAlign parse_odom_eval_align(const std::string& s) {
  if (s == "none") return OdomEvalAlign::kNone;
  if (s == "scale") return OdomEvalAlign::kScale;
  if (s == "scale_7dof") return OdomEvalAlign::kScale7Dof;
  if (s == "7dof") return OdomEvalAlign::k7Dof;
  if (s == "6dof") return OdomEvalAlign::k6Dof;
  throw Error("unknown kitti-odom-eval alignment '" + s + "' (none, scale, scale_7dof, 7dof, 6dof)");
}

OdomEvalResult kitti_odom_eval(IndexedPoses gt, IndexedPoses est, OdomEvalAlign align) {
  for (int64_t f : est.order)
    if (!gt.poses.count(f)) throw Error("estimated frame " + std::to_string(f) + " has no ground truth");
  // Re-express both relative to the estimate's smallest frame; gt only on the estimate's frames.
  const int64_t idx0 = est.poses.begin()->first;
  const Eigen::Matrix4d pred0_inv = est.poses.at(idx0).inverse();
  const Eigen::Matrix4d gt0_inv = gt.poses.at(idx0).inverse();
  for (int64_t f : est.order) {
    est.poses[f] = pred0_inv * est.poses[f];
    gt.poses[f] = gt0_inv * gt.poses[f];
  }
  if (align == OdomEvalAlign::kScale) {
    double num = 0, den = 0;
    for (int64_t f : est.order) {
      Eigen::Vector3d p = est.poses[f].topRightCorner<3, 1>(), q = gt.poses[f].topRightCorner<3, 1>();
      num += p.dot(q);
      den += p.squaredNorm();
    }
    if (!(den > 0)) throw Error("scale alignment: estimate has all positions at the origin");
    for (int64_t f : est.order) est.poses[f].topRightCorner<3, 1>() *= num / den;
  } else if (align != OdomEvalAlign::kNone) {
    std::vector<Eigen::Vector3d> p, q;
    for (int64_t f : est.order) {
      p.push_back(est.poses[f].topRightCorner<3, 1>());
      q.push_back(gt.poses[f].topRightCorner<3, 1>());
    }
    Sim3 S = umeyama(p, q, {}, align != OdomEvalAlign::k6Dof);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = S.R;
    T.topRightCorner<3, 1>() = S.t;
    for (int64_t f : est.order) {
      est.poses[f].topRightCorner<3, 1>() *= S.s;
      if (align != OdomEvalAlign::kScale7Dof) est.poses[f] = T * est.poses[f];
    }
  }
  // Path length over the sorted ground-truth frames (positions as modified above).
  std::vector<int64_t> gt_frames;
  for (const auto& kv : gt.poses) gt_frames.push_back(kv.first);
  std::vector<double> dist{0.0};
  for (size_t i = 0; i + 1 < gt_frames.size(); ++i) {
    Eigen::Vector3d d = gt.poses[gt_frames[i]].topRightCorner<3, 1>() - gt.poses[gt_frames[i + 1]].topRightCorner<3, 1>();
    dist.push_back(dist[i] + std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z()));
  }
  OdomEvalResult r;
  double sum_t = 0, sum_r = 0;
  for (int64_t first = 0; first < int64_t(gt.poses.size()); first += 10) {
    for (double len : kLengths) {
      int64_t last = -1;
      for (size_t i = size_t(first); i < dist.size(); ++i)
        if (dist[i] > dist[size_t(first)] + len) {
          last = int64_t(i);
          break;
        }
      if (last == -1 || !est.poses.count(last) || !est.poses.count(first)) continue;
      // (frame numbers double as positions in the sorted list: ground truth is 0..N-1)
      if (!gt.poses.count(first) || !gt.poses.count(last)) continue;
      Eigen::Matrix4d dgt = gt.poses[first].inverse() * gt.poses[last];
      Eigen::Matrix4d dres = est.poses[first].inverse() * est.poses[last];
      Eigen::Matrix4d e = dres.inverse() * dgt;
      sum_r += rot_err(e) / len;
      sum_t += trans_err(e) / len;
      ++r.n_segments;
    }
  }
  if (r.n_segments > 0) {
    r.t_err = sum_t / double(r.n_segments);
    r.r_err = sum_r / double(r.n_segments);
  }
  double se = 0;
  for (int64_t f : est.order) se += (gt.poses[f].topRightCorner<3, 1>() - est.poses[f].topRightCorner<3, 1>()).squaredNorm();
  r.ate = std::sqrt(se / double(est.order.size()));
  double st = 0, sr = 0;
  size_t n = 0;
  for (size_t k = 0; k + 1 < est.order.size(); ++k) {
    int64_t i = est.order[k];
    if (!est.poses.count(i + 1) || !gt.poses.count(i + 1))
      throw Error("kitti-odom-eval RPE needs frame " + std::to_string(i + 1) + " after frame " +
                  std::to_string(i) + ", which the estimate lacks");
    Eigen::Matrix4d g = gt.poses[i].inverse() * gt.poses[i + 1];
    Eigen::Matrix4d p = est.poses[i].inverse() * est.poses[i + 1];
    Eigen::Matrix4d e = g.inverse() * p;
    st += trans_err(e);
    sr += rot_err(e);
    ++n;
  }
  if (n > 0) {
    r.rpe_trans = st / double(n);
    r.rpe_rot = sr / double(n);
  }
  return r;
}

}  // namespace ffvo::postopt
