// Sim(3) between two chunks from the frames they share: the same frame's same pixel, seen in both
// chunks' point maps, is a correspondence (no feature matching).
//
// Differences from VGGT-Long (spec/long_horizon.md section 4, deliberately not ported):
//   - true weighted Umeyama scale (least squares), not the ratio of RMS radii;
//   - residuals are RELATIVE (divided by the target point's depth in its camera), so far points
//     - whose error grows with depth in a monocular point map - do not dominate, and the Huber
//     threshold means "5 % of depth" in any chunk gauge;
//   - IRLS runs to convergence (relative parameter change < tol) and keeps its last estimate;
//   - everything accumulates in double.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/sim3.h"

namespace ffvo::postopt {

// What a chunk-to-chunk Sim(3) is computed from (camera_align.h says why both exist).
enum class AlignOn { kPoints, kCameras };

struct AlignOptions {
  AlignOn on = AlignOn::kPoints;
  bool with_scale = true;      // false: SE(3) (metric models)
  double conf_factor = 0.1;    // keep pixels with both weights > factor * min(median weights)
  double huber_rel = 0.05;     // Huber threshold on relative residuals
  int max_iters = 20;
  double tol = 1e-7;           // stop when the update is below this (relative)
  int pixel_stride = 1;        // use every n-th pixel (speed on large point maps)
  int min_points = 30;
};

struct Correspondences {
  std::vector<Eigen::Vector3d> src, dst;  // source-chunk and target-chunk gauge
  std::vector<double> w0;                 // confidence weight sqrt(c_src c_dst)
  std::vector<double> depth;              // target point's depth in its camera (target units)
};

// Pixels of the frames both chunks contain (matched by global frame index). Non-finite points
// and low-confidence pixels are skipped.
Correspondences overlap_correspondences(const ChunkData& target, const ChunkData& source,
                                        const AlignOptions& opt);
// Same, but only over the given global frames.
Correspondences overlap_correspondences(const ChunkData& target, const ChunkData& source,
                                        const std::vector<int64_t>& frames, const AlignOptions& opt);

struct AlignResult {
  Sim3 S;                      // source coords -> target coords
  size_t n_points = 0;
  int iterations = 0;
  double rel_rmse = 0;         // weighted RMS of relative residuals over the inliers
  double rel_median = 0;       // median relative residual (all points)
  double inlier_fraction = 0;  // share of points within the Huber threshold
  double length_scale = 0;     // median target depth (target units): chunk's natural length
  bool on_cameras = false;     // computed from the shared frames' camera poses
};

// Robust (Huber IRLS) weighted Sim(3). Throws ffvo::Error with `what` when fewer than
// min_points correspondences survive or the points are degenerate.
AlignResult robust_sim3(const Correspondences& c, const AlignOptions& opt, const std::string& what);

// overlap_correspondences + robust_sim3.
AlignResult align_chunks(const ChunkData& target, const ChunkData& source, const AlignOptions& opt);

}  // namespace ffvo::postopt
