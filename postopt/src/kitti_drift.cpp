// The KITTI devkit's drift metric with its float arithmetic kept step by step.
#include "ffvo/postopt/kitti_drift.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

constexpr float kLengths[8] = {100, 200, 300, 400, 500, 600, 700, 800};
constexpr int kStepSize = 10;  // every second at 10 Hz

std::vector<float> trajectory_distances(const Trajectory& gt) {
  std::vector<float> dist{0.0f};
  for (size_t i = 1; i < gt.size(); ++i) {
    const Eigen::Matrix4d& p1 = gt.poses[i - 1].matrix();
    const Eigen::Matrix4d& p2 = gt.poses[i].matrix();
    float dx = float(p1(0, 3) - p2(0, 3));
    float dy = float(p1(1, 3) - p2(1, 3));
    float dz = float(p1(2, 3) - p2(2, 3));
    // The devkit's sqrt is the C double one: the float sum of squares is widened, the root and
    // the addition happen in double, and only the stored distance is rounded to float. (With a
    // float sqrt three of 14,567 segments of the ORB-SLAM2 runs end one frame off.)
    dist.push_back(float(double(dist[i - 1]) + std::sqrt(double(dx * dx + dy * dy + dz * dz))));
  }
  return dist;
}

int last_frame_from_segment_length(const std::vector<float>& dist, int first, float len) {
  for (size_t i = size_t(first); i < dist.size(); ++i)
    if (dist[i] > dist[size_t(first)] + len) return int(i);
  return -1;
}

float rotation_error(const Eigen::Matrix4d& e) {
  float a = float(e(0, 0)), b = float(e(1, 1)), c = float(e(2, 2));
  float sum = a + b + c;                        // float, as in the devkit
  float d = float(0.5 * (double(sum) - 1.0));   // "0.5*(a+b+c-1.0)": double, stored as float
  return float(std::acos(double(std::max(std::min(d, 1.0f), -1.0f))));  // C acos (double)
}

float translation_error(const Eigen::Matrix4d& e) {
  float dx = float(e(0, 3)), dy = float(e(1, 3)), dz = float(e(2, 3));
  return float(std::sqrt(double(dx * dx + dy * dy + dz * dz)));  // C sqrt (double)
}

std::string line2(float a, float b) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%f %f\n", double(a), double(b));
  return buf;
}

}  // namespace

std::vector<KittiSegment> kitti_segment_errors(const Trajectory& gt, const Trajectory& est) {
  if (gt.size() == 0 || gt.size() != est.size())
    throw Error("KITTI drift needs equal, non-zero pose counts: ground truth " +
                std::to_string(gt.size()) + ", estimate " + std::to_string(est.size()));
  std::vector<KittiSegment> err;
  std::vector<float> dist = trajectory_distances(gt);
  for (int first = 0; first < int(gt.size()); first += kStepSize) {
    for (float len : kLengths) {
      int last = last_frame_from_segment_length(dist, first, len);
      if (last == -1) continue;
      // The devkit inverts with a general (Gauss-Jordan) inverse, not R^T.
      Eigen::Matrix4d dgt = gt.poses[size_t(first)].matrix().inverse() * gt.poses[size_t(last)].matrix();
      Eigen::Matrix4d dres = est.poses[size_t(first)].matrix().inverse() * est.poses[size_t(last)].matrix();
      Eigen::Matrix4d e = dres.inverse() * dgt;
      float r = rotation_error(e), t = translation_error(e);
      float num_frames = float(last - first + 1);
      float speed = float(double(len) / (0.1 * double(num_frames)));
      err.push_back({first, r / len, t / len, len, speed});
    }
  }
  return err;
}

KittiDrift kitti_drift(const std::vector<KittiSegment>& s) {
  if (s.empty()) throw Error("KITTI drift: no segment of 100 m or more (trajectory too short)");
  float t = 0, r = 0;
  for (const auto& e : s) {
    t += e.t_err;
    r += e.r_err;
  }
  float num = float(s.size());
  KittiDrift d;
  d.n_segments = s.size();
  d.t_err = t / num;
  d.r_err = r / num;
  return d;
}

std::string format_segments(const std::vector<KittiSegment>& s) {
  std::string out;
  char buf[160];
  for (const auto& e : s) {
    std::snprintf(buf, sizeof buf, "%d %f %f %f %f\n", e.first_frame, double(e.r_err),
                  double(e.t_err), double(e.len), double(e.speed));
    out += buf;
  }
  return out;
}

std::string format_per_length(const std::vector<KittiSegment>& s, char which) {
  std::string out;
  for (float len : kLengths) {
    float sum = 0, num = 0;
    for (const auto& e : s) {
      if (std::fabs(e.len - len) < 1.0) {
        sum += which == 't' ? e.t_err : e.r_err;
        num++;
      }
    }
    if (num > 2.5) out += line2(len, sum / num);  // the devkit needs at least 3 values
  }
  return out;
}

std::string format_per_speed(const std::vector<KittiSegment>& s, char which) {
  std::string out;
  for (float speed = 2; speed < 25; speed += 2) {
    float sum = 0, num = 0;
    for (const auto& e : s) {
      if (std::fabs(e.speed - speed) < 2.0) {
        sum += which == 't' ? e.t_err : e.r_err;
        num++;
      }
    }
    if (num > 2.5) out += line2(speed, sum / num);
  }
  return out;
}

std::string format_stats(const std::vector<KittiSegment>& all) {
  KittiDrift d = kitti_drift(all);
  return line2(d.t_err, d.r_err);
}

}  // namespace ffvo::postopt
