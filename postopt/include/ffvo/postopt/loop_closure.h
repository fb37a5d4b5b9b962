// From a loop candidate (two frames far apart in time) to a verified Sim(3) loop constraint
// between two chunks: the network is re-run on a window of frames around each end (through a
// callback, so postopt never depends on the model), each half of that loop chunk is aligned to
// its own chunk, and the candidate must pass a geometric verification VGGT-Long lacks:
//   1. both half-alignments are good (inlier share, relative residual);
//   2. cross-end consistency: points the loop chunk puts in front of the other end's cameras must
//      agree with what those cameras see (depth within 10 %) for most pixels - a network fooled
//      by similar-looking places puts one place's geometry where the other's is;
//   3. drift gate: the correction the loop asks for, relative to the path between its ends, and
//      its scale and rotation corrections, stay within what odometry drift can explain.
// Survivors still go into the pose graph under a robust loss (pose_graph.h).
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ffvo/postopt/chunk_align.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/sim3.h"

namespace ffvo::postopt {

// Re-runs the network on `frames` (first window, then second) and returns the loop chunk (kind
// kLoop, its own gauge); nullopt when it cannot (e.g. `ffvo postopt DIR` without a stored loop
// chunk for these frames).
using LoopRunner = std::function<std::optional<ChunkData>(const std::vector<int64_t>& frames)>;

struct LoopVerifyOptions {
  int window = 10;                      // frames per end
  double min_inlier_fraction = 0.5;
  double max_rel_rmse = 0.08;
  double min_cross_consistency = 0.6;   // share of co-visible pixels with agreeing depth
  int min_cross_pixels = 50;
  double max_correction_rel = 0.35;     // |position correction| / odometry path between the ends
  double max_log_scale_correction = 0.7;
  double max_rotation_correction_deg = 45;
};

// Share of the second window's confident points, seen by a first-window camera, whose depth
// agrees with that camera's own point map (intrinsics fitted from the local point maps).
// Returns -1 when fewer than min_pixels are co-visible.
double cross_end_consistency(const ChunkData& loop, const std::vector<int64_t>& first,
                             const std::vector<int64_t>& second, int min_pixels);

struct LoopMeasurement {
  Sim3 Z;                 // chunk a coords -> chunk b coords
  AlignResult a, b;       // the two half-alignments
  double cross = -1;      // cross_end_consistency
};

// Throws ffvo::Error when a half-alignment fails outright (too few points, degenerate).
LoopMeasurement measure_loop(const ChunkData& chunk_a, const ChunkData& chunk_b, const ChunkData& loop,
                             const std::vector<int64_t>& window_a, const std::vector<int64_t>& window_b,
                             const AlignOptions& align, const LoopVerifyOptions& opt);

// Frames of `chunk_frames` (sorted) forming a window of `size` around `centre`, clamped inside.
std::vector<int64_t> window_around(const std::vector<int64_t>& chunk_frames, int64_t centre, int size);

}  // namespace ffvo::postopt
