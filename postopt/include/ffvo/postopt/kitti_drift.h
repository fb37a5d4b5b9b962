// KITTI odometry drift, computed exactly as the KITTI devkit's evaluate_odometry.cpp does:
// segments of 100, 200, ..., 800 m of ground-truth path starting every 10th frame; per segment
// the relative-pose error (est_delta^-1 * gt_delta) gives r_err (rad) and t_err (m), both divided
// by the segment length. The devkit keeps path lengths and errors in 32-bit floats; so does this
// code, because float rounding decides which frame ends a segment and what the files print.
//
// Its outputs are reproduced byte for byte (tests/postopt/kitti_drift_test.cpp):
//   errors/NN.txt         "first_frame r_err t_err len speed" per segment      (format_segments)
//   plot_error/NN_tl.txt  mean t_err per length, NN_rl.txt mean r_err          (format_per_length)
//   plot_error/NN_ts.txt  mean t_err per speed bin (2..24 m/s), NN_rs.txt      (format_per_speed)
//   stats.txt             "t_err r_err" over all segments of all sequences     (format_stats)
// Human units: t_err % = 100 t_err, r_err deg/100 m = r_err * 180/pi * 100.
#pragma once
#include <string>
#include <vector>

#include "ffvo/postopt/trajectory_io.h"

namespace ffvo::postopt {

struct KittiSegment {
  int first_frame = 0;
  float r_err = 0, t_err = 0;  // per metre (rad/m, m/m)
  float len = 0, speed = 0;    // m, m/s (10 Hz assumed, as the devkit)
};

// Throws ffvo::Error when the pose counts differ (the devkit refuses too) or are empty.
std::vector<KittiSegment> kitti_segment_errors(const Trajectory& gt, const Trajectory& est);

struct KittiDrift {
  size_t n_segments = 0;
  float t_err = 0, r_err = 0;  // devkit averages (float sums, as saveStats)
  double t_err_percent() const { return 100.0 * double(t_err); }
  double r_err_deg_per_100m() const { return double(r_err) * 180.0 / M_PI * 100.0; }
};
KittiDrift kitti_drift(const std::vector<KittiSegment>& segments);  // throws when empty

std::string format_segments(const std::vector<KittiSegment>& s);
// which = 't' or 'r'.
std::string format_per_length(const std::vector<KittiSegment>& s, char which);
std::string format_per_speed(const std::vector<KittiSegment>& s, char which);
std::string format_stats(const std::vector<KittiSegment>& all_sequences);

}  // namespace ffvo::postopt
