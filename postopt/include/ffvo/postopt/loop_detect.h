// Loop candidates from the network's own per-frame features (no second network): cosine
// similarity, top-k per query frame among frames at least `min_gap` frames earlier, a similarity
// threshold, and non-maximum suppression around accepted loops. Verification happens later, on
// the network's re-run of both ends (loop_closure.h).
#pragma once
#include <cstdint>
#include <vector>

namespace ffvo::postopt {

struct LoopDetectOptions {
  int top_k = 5;
  double min_similarity = 0.85;
  int min_gap = 240;       // frames; closer pairs are already tied by the chunk chain
  int nms_radius = 25;     // frames: an accepted (i, j) suppresses (i', j') with both ends within
  int max_loops = 200;
  // Standardise each feature dimension over the drive (subtract its mean, divide by its spread)
  // before the cosine. The shipped network's camera tokens share a large common component (raw
  // cosine 0.95-0.9998 between any two frames of a drive), which hides the place-specific part.
  bool standardize = false;
};

struct LoopCandidate {
  int64_t later = 0, earlier = 0;  // frame indices, later > earlier
  double similarity = 0;
};

// features: n x dim row-major (any scale; rows are L2-normalised here, zero rows never match).
// frames: the global frame index of each row (increasing). Sorted by similarity, descending.
std::vector<LoopCandidate> detect_loops(const std::vector<float>& features, int dim,
                                        const std::vector<int64_t>& frames, const LoopDetectOptions& opt);

}  // namespace ffvo::postopt
