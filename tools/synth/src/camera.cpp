#include "ffvo/synth/camera.h"

#include <cmath>

#include "ffvo/runtime/error.h"

namespace ffvo::synth {

Intrinsics intrinsics_from_hfov(int width, int height, double hfov_deg) {
  if (width <= 0 || height <= 0) throw Error("synth: image size must be positive");
  if (!(hfov_deg > 10.0 && hfov_deg < 170.0))
    throw Error("synth: horizontal field of view must be between 10 and 170 degrees");
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  k.fy = k.fx;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Intrinsics supersampled(const Intrinsics& k, int factor) {
  // Sample (factor*u + j) of the big image covers pixel u; its centre is at
  // factor*u + (factor-1)/2 in big-image coordinates.
  Intrinsics s;
  s.width = k.width * factor;
  s.height = k.height * factor;
  s.fx = k.fx * factor;
  s.fy = k.fy * factor;
  s.cx = k.cx * factor + 0.5 * (factor - 1);
  s.cy = k.cy * factor + 0.5 * (factor - 1);
  return s;
}

void world_to_clip(const Intrinsics& k, const Pose& pose, double n, double f, float out[16]) {
  // Window x of pixel centre u is u + 0.5; window y runs up, so row v sits at H - v - 0.5.
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  const double W = k.width, H = k.height;
  P(0, 0) = 2.0 * k.fx / W;
  P(0, 2) = 2.0 * (k.cx + 0.5) / W - 1.0;
  P(1, 1) = -2.0 * k.fy / H;
  P(1, 2) = 1.0 - 2.0 * (k.cy + 0.5) / H;
  P(2, 2) = (f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = 1.0;
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.topLeftCorner<3, 3>() = pose.R.transpose();
  V.topRightCorner<3, 1>() = -pose.R.transpose() * pose.t;
  Eigen::Matrix4d M = P * V;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[c * 4 + r] = float(M(r, c));
}

void frag_to_ray(const Intrinsics& k, const Pose& pose, float out[16]) {
  // u = gx - 0.5, v = H - gy - 0.5; ray_cam = ((u - cx)/fx, (v - cy)/fy, 1).
  Eigen::Matrix3d A;
  A << 1.0 / k.fx, 0.0, (-0.5 - k.cx) / k.fx,
       0.0, -1.0 / k.fy, (k.height - 0.5 - k.cy) / k.fy,
       0.0, 0.0, 1.0;
  Eigen::Matrix3d M = pose.R * A;
  for (int i = 0; i < 16; ++i) out[i] = 0.f;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) out[c * 4 + r] = float(M(r, c));
  out[15] = 1.f;
}

}  // namespace ffvo::synth
