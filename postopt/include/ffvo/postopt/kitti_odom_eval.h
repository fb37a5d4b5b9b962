// The evaluation protocol of kitti-odom-eval (Huangying-Zhan/kitti_odom_eval), kept as an
// option because many papers report its numbers. It differs from the devkit and from evo:
//   - result files may carry a frame index as a 13th (first) column; only those frames count;
//   - both trajectories are first re-expressed relative to the estimate's first frame (and
//     only the ground-truth frames present in the estimate are re-expressed - a quirk that
//     changes the path length when the estimate skips frames; reproduced on purpose);
//   - optional alignment on positions (6dof / 7dof Umeyama, scale-only least squares, or
//     scale_7dof: 7-DoF fit but only the scale applied);
//   - drift as the devkit's segments but in double precision; ATE = RMSE of position errors;
//   - RPE = MEAN (not RMSE) of the frame-to-frame relative translation / rotation error.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ffvo::postopt {

// Frame index -> 4x4 pose, plus the order in which the file listed the frames (python dict
// order, which decides the RPE pairs).
struct IndexedPoses {
  std::map<int64_t, Eigen::Matrix4d> poses;
  std::vector<int64_t> order;
};

// 12 numbers (frame = line number, from 0) or 13 (first = frame index) per line; errors name
// the file and line. A repeated frame index is an error (kitti-odom-eval would silently keep
// the last one).
IndexedPoses read_kitti_indexed(const std::string& path);

enum class OdomEvalAlign { kNone, kScale, kScale7Dof, k7Dof, k6Dof };
OdomEvalAlign parse_odom_eval_align(const std::string& s);  // none|scale|scale_7dof|7dof|6dof

struct OdomEvalResult {
  double t_err = 0, r_err = 0;     // mean over segments, per metre
  double ate = 0;                  // m
  double rpe_trans = 0, rpe_rot = 0;  // m, rad (means over consecutive frame pairs)
  size_t n_segments = 0;
  double t_err_percent() const { return t_err * 100.0; }
  double r_err_deg_per_100m() const { return r_err / M_PI * 180.0 * 100.0; }
  double rpe_rot_deg() const { return rpe_rot * 180.0 / M_PI; }
};

// Throws ffvo::Error when an estimated frame has no ground truth, or RPE needs frame i+1 that
// the estimate lacks.
OdomEvalResult kitti_odom_eval(IndexedPoses gt, IndexedPoses est, OdomEvalAlign align);

}  // namespace ffvo::postopt
