// The pinhole camera of a synthetic sequence and the GL matrices that render exactly it.
// Conventions (those of KITTI and OpenCV): camera axes x right, y down, z forward; pixel (u, v)
// has its centre at integer coordinates, u to the right, v down, (0, 0) the top-left pixel.
// World axes: x, y horizontal, z up.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ffvo::synth {

struct Intrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Vector2d project(const Eigen::Vector3d& p_cam) const {
    return {fx * p_cam.x() / p_cam.z() + cx, fy * p_cam.y() / p_cam.z() + cy};
  }
};

// Square pixels, principal point at the image centre, horizontal field of view in degrees.
Intrinsics intrinsics_from_hfov(int width, int height, double hfov_deg);

// The intrinsics of an image `factor` times larger whose factor x factor pixel blocks average
// to the pixels of `k`; for odd factors the centre sample of each block lies exactly on the
// pixel centre of `k` (that is where depth is read).
Intrinsics supersampled(const Intrinsics& k, int factor);

// Camera-to-world rigid transform.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p_world) const { return R.transpose() * (p_world - t); }
};

// Column-major 4x4 world -> clip matrix for a viewport of k.width x k.height pixels, and the
// 3x3 (stored in a 4x4) that maps (gl_FragCoord.x, gl_FragCoord.y, 1) to a world ray direction.
void world_to_clip(const Intrinsics& k, const Pose& pose, double near_m, double far_m, float out[16]);
void frag_to_ray(const Intrinsics& k, const Pose& pose, float out[16]);

}  // namespace ffvo::synth
