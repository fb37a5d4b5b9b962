// Ground-truth revisits of a rendered drive: pairs of frames far apart in time whose views
// overlap, measured on the rendered depth itself (not on positions and headings): a depth sample
// of frame b counts as seen by frame a when it projects into a's image at the depth a rendered
// there. Written as revisits.txt in the sequence folder (docs/synth.md "revisits.txt"); the loop
// evaluation (tools/eval_loops.sh) scores loop candidates against it.
#pragma once
#include <string>
#include <vector>

#include "ffvo/synth/camera.h"

namespace ffvo::synth {

struct RevisitOptions {
  int min_gap = 100;        // frames: closer pairs are not revisits, just the same stretch of road
  double near_m = 40.0;     // only samples this close to both cameras count (the shared near scene)
  double min_overlap = 0.1; // pairs below this (either direction) are not written
  double depth_tol = 0.1;   // relative depth agreement of a sample with the other frame's depth
  int max_frames = 20000;   // longer drives: O(n^2) pairs, not computed
};

struct RevisitPair {
  int earlier = 0, later = 0;
  double seen_by_earlier = 0;  // share of the later frame's near samples the earlier frame sees
  double seen_by_later = 0;    // and the other way round
  double overlap() const { return seen_by_earlier < seen_by_later ? seen_by_earlier : seen_by_later; }
};

// Collects a coarse depth grid per frame while a drive renders, then finds the pairs.
class RevisitRecorder {
 public:
  RevisitRecorder(const Intrinsics& k, const RevisitOptions& opt);
  // z: k.width x k.height, metres along the optical axis, 0 = nothing hit.
  void add_frame(const Pose& camera_to_world, const std::vector<float>& z);
  std::vector<RevisitPair> pairs() const;
  int frames() const { return int(poses_.size()); }
  const RevisitOptions& options() const { return opt_; }

 private:
  double seen_share(int a, int b) const;  // share of b's near samples that a sees
  Intrinsics k_;
  RevisitOptions opt_;
  int step_ = 1, gw_ = 0, gh_ = 0;         // grid: every step-th pixel, gw x gh samples
  std::vector<Pose> poses_;
  std::vector<std::vector<float>> grid_z_; // per frame, gw x gh depths (0 = none)
};

// The file's text: a commented header naming the columns and settings, then one pair per line.
std::string revisits_text(const RevisitRecorder& rec, const std::vector<RevisitPair>& pairs);

}  // namespace ffvo::synth
