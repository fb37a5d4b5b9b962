// Camera trajectories and their file formats (KITTI, TUM, EuRoC CSV).
//
// A Trajectory is a list of camera-to-world poses, optionally with one timestamp (seconds) per
// pose. Readers reject any malformed content with an ffvo::Error naming the file and the 1-based
// line ("path:12: expected 12 numbers, found 11") - a trajectory is never silently shortened.
// Blank lines and lines starting with '#' are skipped (they carry no pose).
//
//   KITTI : 12 numbers per line, row-major 3x4 [R | t] camera-to-world; no timestamps.
//   TUM   : "timestamp tx ty tz qx qy qz qw" (seconds, quaternion x y z w), space separated.
//   EuRoC : CSV "timestamp_ns, px, py, pz, qw, qx, qy, qz[, more columns ignored]" (ground-truth
//           state files carry velocities and biases after the pose; they are ignored).
// Quaternions are normalised on reading (files carry 6-9 digits); a zero quaternion is an error.
// KITTI rotation blocks are kept exactly as written (evo does the same), not re-orthonormalised.
#pragma once
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace ffvo::postopt {

enum class TrajectoryFormat { kKitti, kTum, kEuroc };

struct Trajectory {
  std::vector<Eigen::Isometry3d> poses;  // camera-to-world
  std::vector<double> timestamps;        // seconds; empty, or one per pose

  size_t size() const { return poses.size(); }
  bool has_timestamps() const { return !timestamps.empty(); }
  Eigen::Vector3d position(size_t i) const { return poses[i].translation(); }
};

// "kitti" | "tum" | "euroc" (case-insensitive); throws ffvo::Error naming the bad value.
TrajectoryFormat parse_trajectory_format(const std::string& name);
const char* trajectory_format_name(TrajectoryFormat f);
// From the file name: *.csv -> EuRoC, *.tum -> TUM; otherwise by the first data line's field
// count (12 -> KITTI, 8 -> TUM). Throws naming the file when it cannot tell.
TrajectoryFormat guess_trajectory_format(const std::string& path);

Trajectory read_kitti(const std::string& path);
Trajectory read_tum(const std::string& path);
Trajectory read_euroc(const std::string& path);
Trajectory read_trajectory(const std::string& path, TrajectoryFormat format);

// Writers go through ffvo::AtomicFile (temp name, then rename); %.9g-precision or better.
// write_tum/write_euroc require timestamps (throw otherwise); write_kitti ignores them.
void write_kitti(const std::string& path, const Trajectory& t);
void write_tum(const std::string& path, const Trajectory& t);
void write_euroc(const std::string& path, const Trajectory& t);
void write_trajectory(const std::string& path, const Trajectory& t, TrajectoryFormat format);

// Throws ffvo::Error (naming `what`) when a pose has a non-finite entry or timestamps are
// present but not one per pose or going backwards (equal stamps are allowed,
// as in real TUM/EuRoC ground truth).
void check_trajectory(const Trajectory& t, const std::string& what);

}  // namespace ffvo::postopt
