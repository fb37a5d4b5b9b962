// The long-horizon back end: chunks arrive one at a time (streaming), each is aligned to the
// previous one as it arrives (only that one chunk is held in memory, so memory stays bounded for
// drives of any length: per frame only a pose, its chunk and its feature vector are kept), and
// finish() detects loops, verifies them on the network's re-run, solves the Sim(3) pose graph and
// yields the final per-frame poses and per-chunk Sim(3) transforms (for the fused cloud, map/).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "ffvo/postopt/chunk_align.h"
#include "ffvo/postopt/loop_closure.h"
#include "ffvo/postopt/loop_detect.h"
#include "ffvo/postopt/pose_graph.h"
#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/runtime/json.h"

namespace ffvo::postopt {

struct PostoptOptions {
  AlignOptions align;
  LoopDetectOptions detect;
  LoopVerifyOptions verify;
  PoseGraphOptions graph;
  bool loops = true;
  double sigma_per_residual = 0.3;  // edge sigma = this x alignment rel_rmse (>= sigma_floor)
  double sigma_floor = 1e-4;
  // A sequential alignment below this inlier share or above this relative RMS flags its chunk.
  double bad_inlier_fraction = 0.5, bad_rel_rmse = 0.08;
};

struct LoopRecord {
  LoopCandidate cand;
  int chunk_a = -1, chunk_b = -1;
  std::string verdict;        // "accepted", "rejected: ...", "skipped: ..."
  double cross = -1, correction_rel = 0, inlier_a = 0, inlier_b = 0;
  int edge = -1;              // index in the pose graph's edge list
  bool injected = false;      // candidate came from add_loop_candidates
};

// A chunk whose alignment to its predecessor looks wrong (few inliers, large residual, or an
// overlap with frames missing): reported by id in report.json and by the front ends on stderr.
struct BadChunk {
  int64_t id = -1;
  std::string reason;
};

struct PostoptReport {
  size_t n_chunks = 0, n_frames = 0;
  std::vector<BadChunk> bad_chunks;
  std::vector<AlignResult> sequential;  // chunk k-1 <- chunk k, index k-1
  std::vector<LoopRecord> loops;
  PoseGraphReport graph;
  double seconds_align = 0, seconds_loops = 0, seconds_graph = 0;
  Json to_json() const;
};

// Loops and the pose graph on the chunks added so far (PostOptimizer::live_loops): what finish()
// would give if the drive ended now, without changing the optimizer.
struct LiveLoops {
  size_t chunks = 0, accepted = 0;
  std::vector<LoopRecord> loops;
  std::vector<Sim3> chunk_to_world;  // odometry when no loop was accepted
  Trajectory poses;                  // frames 0..n-1 so far, camera-to-world
  PoseGraphReport graph;
};

class PostOptimizer {
 public:
  // loader(id) returns sequential chunk `id` with all parts (used again for loop constraints).
  using ChunkLoader = std::function<ChunkData(int64_t id)>;
  // Called from add_chunk with frames whose pose will not change before finish() (odometry).
  using FinalFrames = std::function<void(const std::vector<int64_t>& frames, const std::vector<Eigen::Isometry3d>& poses)>;

  PostOptimizer(PostoptOptions opt, ChunkLoader loader, LoopRunner runner);
  void on_final_frames(FinalFrames f) { final_frames_ = std::move(f); }

  // Chunks must come in id order 0, 1, 2, ... and share frames with their predecessor.
  void add_chunk(const ChunkData& c);
  // Extra candidates (tests and the validation's injected false loops); verified like any other.
  void add_loop_candidates(const std::vector<LoopCandidate>& c);
  // Loops + pose graph; callable once after the last chunk.
  const PostoptReport& finish();
  // The same on the chunks so far, leaving the optimizer as it was (a live feed's mid-drive loop
  // closure): after the last chunk it gives finish()'s poses. Loop chunks come through the
  // runner as in finish() (a caching runner makes the later finish() reuse them).
  LiveLoops live_loops() const;

  Trajectory frame_poses() const;                 // frames 0..n-1, camera-to-world
  Trajectory odometry_poses() const;              // the same from the chained alignments only
  const std::vector<Sim3>& chunk_to_world() const { return nodes_; }
  // Per chunk added so far, from the chained alignments (what chunk_to_world() starts from).
  const std::vector<Sim3>& odometry_chunk_to_world() const { return odom_; }
  const PostoptReport& report() const { return report_; }

 private:
  struct Node {
    int64_t id;
    std::vector<int64_t> frames;
    std::vector<Eigen::Isometry3d> poses;
    double length;           // extent, chunk units
    Eigen::Vector3d centre;  // camera centroid, chunk units
  };
  int owner_of(int64_t frame) const;
  Trajectory poses_with(const std::vector<Sim3>& T) const;
  // Verifies the loop candidates on the chunks so far: accepted loops go to *edges, every
  // verdict to *records; nothing else changes.
  void verify_loops(std::vector<PoseGraphEdge>* edges, std::vector<LoopRecord>* records) const;

  PostoptOptions opt_;
  ChunkLoader loader_;
  LoopRunner runner_;
  FinalFrames final_frames_;
  std::vector<Node> chunks_;
  std::vector<Sim3> odom_, nodes_;
  std::vector<PoseGraphEdge> edges_;
  std::vector<int> owner_;            // frame -> chunk whose centre is nearest
  std::vector<float> features_;       // frame x dim (owner chunk's)
  int dim_ = 0;
  ChunkData prev_;
  std::vector<LoopCandidate> extra_;
  PostoptReport report_;
  bool finished_ = false;
};

}  // namespace ffvo::postopt
