// ffvo::Pipeline: the whole product behind one object (the model of ORB-SLAM3's System): feed
// frames as they arrive, get poses as chunks complete, finish to close loops and get the final
// trajectory and map. The CLI's `ffvo run` (offline and --online), the Python bindings and a
// vehicle integrator all drive this same class.
//
// Data flow. push() converts and resizes each frame to the network's input size and keeps it
// until no chunk needs it. When the last frame of a window arrives (windows of `chunk` frames
// sharing `overlap` with the next, postopt/chunk_schedule.h), the window goes to a worker
// thread that runs the network, commits the chunk to the chunk store on disk (work_dir), aligns
// it to its predecessor (Sim(3), streaming: one chunk in memory) and reports the poses that are
// final for odometry (callback and poll()). finish() runs the tail window, detects and
// verifies loops (re-running the network on the frames the store kept), solves the pose graph
// and returns the final trajectory. Memory is bounded in drive length: one window of resized
// frames (plus queued windows), a pose and a descriptor per frame; the chunks live on disk.
//
// Threads. push(), poll(), snapshot() and finish() may be called from one producer thread;
// the chunk callback runs on the worker thread (keep it short, or hand over to your own
// queue). push() blocks only when `max_pending_chunks` windows already wait for the network.
// Loop closure and the pose graph run in finish(), after the last chunk: during the drive the
// poses are the chained (odometry) alignment.
#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ffvo/map/cloud.h"
#include "ffvo/model/run_settings.h"
#include "ffvo/postopt/post_optimizer.h"
#include "ffvo/postopt/postopt_config.h"
#include "ffvo/postopt/sim3.h"
#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/runtime/json.h"

namespace ffvo::model {
class Model;
}
namespace ffvo::postopt {
class ChunkStore;
}

namespace ffvo {

// An 8-bit frame the caller owns; push() copies what it needs before returning.
struct FrameView {
  const uint8_t* data = nullptr;
  int width = 0, height = 0;
  int channels = 3;   // 3: RGB (R first), 1: grey (used as R = G = B)
  size_t stride = 0;  // bytes from one row to the next; 0: width * channels (packed)
};

enum class PoseHead {
  kFfvo,  // the FFVO pose decoder (the product)
  kPi3,   // pi3's camera head (the ablation baseline); needs a blob that has it
};

struct PipelineOptions {
  // ---- model
  std::string model_path;  // the .ffvo weight blob (required)
  int threads = 0;         // worker threads for the network; 0: every core

  // ---- run settings: unset means the model's own (blob metadata, `ffvo defaults`), else the
  // built-ins of pipeline/settings.h (518 / 120 / 60 / 0.1: the full-size pi3's).
  model::RunSettingsRequest settings;

  // ---- poses
  PoseHead pose_head = PoseHead::kFfvo;
  // true: the FFVO decoder's translations brought into the point maps' unit, so pose * point is
  // one consistent chunk (model/pose_gauge.h); false: as the decoder gives them (scene units).
  bool pose_in_point_units = true;

  // ---- storage
  std::string work_dir;          // the chunk store folder (required): created, or resumed
  int64_t expected_frames = 0;   // frames the input will have, when known (offline); 0: online
  bool resume = false;           // keep an earlier run's committed chunks (needs expected_frames)
  std::string source_description = "frames pushed through ffvo::Pipeline";  // recorded in the store
  // Recorded in the store too, after the model path: a resume with another pose head or unit
  // is refused instead of mixing two kinds of chunks. Empty: made from pose_head / units.
  std::string model_description;

  // ---- back end (postopt/post_optimizer.h): the CLI's flag defaults (postopt_config.h), so a
  // program and `ffvo run` give the same poses; postopt.loops = false skips loop closure.
  postopt::PostoptOptions postopt = postopt::default_postopt_options();

  // ---- map (fuse_map())
  double voxel = 0;        // voxel edge in output units; 0: 1/100 of the first chunk's median depth
  bool edge_filter = true; // pi3's depth / normal edge filter on the fused points

  // ---- flow control
  int max_pending_chunks = 1;  // complete windows waiting for the network before push() blocks

  // ---- loop closure during the drive
  // When the worker has no window waiting and at least this many chunks arrived since its last
  // pass, it runs loop detection, verification and the pose graph on the chunks so far
  // (PostOptimizer::live_loops) and reports a LoopUpdate. The loop chunks it computes stay in
  // the store, so finish() reuses them; finish()'s result is bitwise the same with or without
  // passes. No pass runs once finish() has begun. 0: loops only in finish(). Needs postopt.loops.
  int live_loop_every = 0;
};

// A mid-drive loop pass (live_loop_every > 0): the trajectory so far with the loops closed.
struct LoopUpdate {
  int64_t chunks = 0;          // chunks the pass saw
  size_t candidates = 0, accepted = 0;
  postopt::Trajectory poses;   // frames 0..n-1 of those chunks, camera-to-world, chunk-0 gauge
  double seconds = 0;          // the pass's time on the worker
};

// One completed chunk, as reported during the drive.
struct ChunkResult {
  int64_t chunk = 0;                     // sequential chunk number, 0, 1, 2, ...
  int64_t begin = 0, end = 0;            // its frames [begin, end)
  bool resumed = false;                  // read back from the store (resume), not computed
  // The chunk's frames begin..end-1 with their camera-to-world poses in chunk 0's gauge, from
  // the chained alignments (odometry, before loop closure). The first `final_frames` frames of
  // the drive keep these poses until finish(); later ones (this chunk's share of the next
  // overlap) may still be replaced by the next chunk's.
  std::vector<int64_t> frames;
  std::vector<Eigen::Isometry3d> poses;
  int64_t final_frames = 0;
  // Alignment to the previous chunk (chunk 0: inliers 1, rmse 0).
  double inlier_fraction = 1, rel_rmse = 0;
  bool flagged = false;                  // looks wrong (postopt's bad-chunk rule); reason says why
  std::string flag_reason;
  double network_s = 0;                  // the network's time for this chunk
  double store_s = 0;                    // committing it to disk and reading it back as stored
  double align_s = 0;                    // its Sim(3) alignment to the previous chunk
  // From the push() of the chunk's last frame (finish() for the tail) to this report.
  double latency_s = 0;
};

struct PipelineStats {
  int64_t frames_pushed = 0, chunks_run = 0, chunks_resumed = 0;
  double network_s = 0;       // summed over chunks
  int network_width = 0, network_height = 0;
};

struct PipelineResult {
  postopt::Trajectory poses;     // every frame, camera-to-world, chunk-0 gauge, loops closed; with timestamps
  postopt::Trajectory odometry;  // the same from the chained alignments only
  std::vector<postopt::Sim3> chunk_to_world;  // per sequential chunk
  postopt::PostoptReport details;  // the back end's report: sequential alignments, loops, graph
  Json report;                     // the same as written to postopt.json
};

struct FusedMap {
  map::Cloud cloud;
  double voxel = 0;
  size_t voxels = 0, frames = 0;
  double memory_mib = 0;
};

class Pipeline {
 public:
  // Loads the model and opens (or resumes) the chunk store. Throws ffvo::Error for a bad model
  // file, bad settings or an unusable work_dir.
  explicit Pipeline(const PipelineOptions& opt);
  // Stops after the chunk the network is running (it is committed); queued windows are dropped.
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  const model::RunSettings& settings() const;   // what was chosen, and from where
  model::Model& model();
  const postopt::ChunkStore& store() const;  // valid for the pipeline's lifetime

  // Called on the worker thread for each completed chunk (set before the first push).
  void on_chunk(std::function<void(const ChunkResult&)> cb);

  // One frame, timestamps strictly increasing (seconds). Throws ffvo::Error, and keeps every
  // committed chunk, for: a frame whose size differs from the first, a timestamp not after the
  // previous one, a null or malformed view, a push after finish(), or a failure of the worker
  // (the network, the disk), which is re-thrown here with its message.
  // `name` (a file, "drive.mp4 frame 12") is what error messages call the frame; default "frame N".
  void push(const FrameView& frame, double timestamp, const std::string& name = "");

  // Called on the worker thread after each mid-drive loop pass (set before the first push).
  void on_loop_update(std::function<void(const LoopUpdate&)> cb);

  // Chunks completed since the last poll (in order), for callers who prefer polling.
  std::vector<ChunkResult> poll();
  // The latest mid-drive loop pass, if any ran.
  std::optional<LoopUpdate> latest_loop_update();
  // Waits until every complete window pushed so far is processed (and a loop pass it made due
  // has run); re-throws a worker failure. For callers who want to step in lockstep (tests).
  void drain();

  // The odometry trajectory so far (frames whose pose is final), chunk-0 gauge.
  postopt::Trajectory snapshot_trajectory();
  // The map from the chunks committed so far (reads them from disk: seconds for a long drive).
  FusedMap snapshot_map();

  // Runs the tail window, waits for the worker, closes loops, solves the pose graph. Once.
  const PipelineResult& finish();
  // The global cloud from every chunk with the final per-chunk Sim(3)s (after finish()).
  FusedMap fuse_map();

  PipelineStats stats();
  int64_t frames_pushed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffvo
