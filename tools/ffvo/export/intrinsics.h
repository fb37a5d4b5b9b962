// Camera intrinsics for a run: estimated from the network's own local point maps (π³ predicts
// none), or given by the user (--intrinsics fx,fy,cx,cy or a KITTI calib.txt).
//
// Estimation. A local point (X, Y, Z) at pixel (u, v) of a pinhole camera satisfies
// u = fx X/Z + cx and v = fy Y/Z + cy. With the principal point at the image centre (or fitted
// too), each axis is a 1- (2-) parameter linear least-squares problem over every confident
// pixel of a chunk, solved by iteratively reweighted least squares with Tukey's biweight on
// residuals scaled by their MAD, so sky, edges and flying pixels do not pull it. One chunk gives
// one estimate; the drive's value is the median over chunks.
//
// Conventions. All intrinsics here are OpenCV / KITTI style: pixel centres at integer
// coordinates, so the centre of a W-pixel row is (W - 1) / 2. COLMAP puts pixel centres at
// +0.5 (colmap_principal_point). Network-resolution values are brought to the input image's
// resolution with the separate x and y resize factors (pi3 rounds the height to a multiple of 14).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "ffvo/runtime/json.h"

namespace ffvo::exporter {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels, OpenCV convention
  int width = 0, height = 0;              // the image size they apply to
};

// The point maps of one chunk: frames x height x width x 3 local points (camera axes, z forward)
// and frames x height x width confidence logits.
struct PointMapsView {
  const float* points = nullptr;
  const float* conf_logits = nullptr;
  size_t frames = 0;
  int width = 0, height = 0;
};

struct FocalEstimate {
  Intrinsics k;              // at the point-map resolution
  size_t points = 0;         // confident pixels used
  double inlier_fraction = 0;
  double rms_px = 0;         // RMS residual of the inliers, point-map pixels
  bool ok = false;           // enough confident pixels spread over the image
};

struct FocalOptions {
  // Confident pixels: sigmoid(logit) above this and, since the scale of confidences differs
  // between models, among the chunk's `conf_quantile` most confident.
  double conf_threshold = 0.1;
  double conf_quantile = 0.5;
  bool principal_point = false;   // fit cx, cy too (default: the image centre)
  size_t min_points = 500;
};

FocalEstimate estimate_focal(const PointMapsView& maps, const FocalOptions& opt);

// The median of the usable estimates (fx, fy, cx, cy each); throws when none is usable.
Intrinsics combine_focal(const std::vector<FocalEstimate>& chunks);

// Intrinsics of an image of size (w, h) resized to (to_w, to_h).
Intrinsics rescale(const Intrinsics& k, int to_w, int to_h);

// "fx,fy,cx,cy" (four numbers) or the path of a KITTI calib.txt (P2, else P0). The image size
// is set to (width, height) and the values are checked against it: throws ffvo::Error naming the
// option or file when they are not finite, not positive, the principal point lies outside the
// image or fx / fy is outside [0.5, 2].
Intrinsics parse_intrinsics(const std::string& arg, int width, int height);
void check_intrinsics(const Intrinsics& k, const std::string& what);

Json intrinsics_json(const Intrinsics& k);
Intrinsics intrinsics_from_json(const Json& j, const std::string& what);

}  // namespace ffvo::exporter
