// Inspecting the aligned point maps of a finished `ffvo run` folder (`ffvo render RUN_DIR
// --inspect`, `ffvo view RUN_DIR`): the chosen chunks' per-frame point maps placed in the world
// by the run's final chunk Sim(3)s (run_frames.json), each point tagged with its chunk, frame and
// confidence so that the viewer colours them by chunk (two overlapping chunks that disagree show
// as two surfaces), frame, confidence or height; the selected frame's input image in its
// frustum; each shown chunk's sequential alignment (postopt.json) as text; accepted loops as
// lines between chunk centres. Only the shown chunks are read, one at a time, and points are
// thinned to a budget, so memory does not grow with the run.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/viewer/render_options.h"
#include "ffvo/viewer/scene.h"
#include "run_export.h"

namespace ffvo::cli {

// The colours of loop edges and of the selected frame's frustum and image border.
constexpr std::array<uint8_t, 3> kInspectLoopColour{{255, 60, 200}};
constexpr std::array<uint8_t, 3> kInspectHighlight{{255, 225, 0}};

// One sequential alignment from postopt.json: chunk `chunk` registered onto chunk - 1.
struct ChunkAlignment {
  bool present = false;
  double rel_rmse = 0, inlier_fraction = 0, scale = 1;
};

// What a run folder says, from its small files (no point maps read). Move only: `chunks`
// points into `store`'s entries.
struct RunInspection {
  RunInspection() = default;
  RunInspection(const RunInspection&) = delete;
  RunInspection& operator=(const RunInspection&) = delete;
  RunInspection(RunInspection&&) = default;
  RunInspection& operator=(RunInspection&&) = default;
  std::string dir;
  exporter::RunFrames frames;                        // run_frames.json
  postopt::ChunkStore store;                         // chunks/ (manifest only)
  std::vector<const postopt::ChunkEntry*> chunks;    // sequential, slot k = chunk k
  postopt::Trajectory poses;                         // poses_kitti.txt: the final camera-to-world poses
  bool has_postopt = false;
  std::vector<ChunkAlignment> align;                 // per chunk slot (slot 0 never aligned)
  std::vector<std::pair<size_t, size_t>> loops;      // accepted loops: chunk pairs
  double fx = 0, fy = 0, cx = 0, cy = 0;             // network resolution (intrinsics.json, else a guess)
};
// Throws ffvo::Error naming the file: run_frames.json / poses_kitti.txt / chunks/ missing or
// damaged, a chunk file missing, chunk counts that disagree, a damaged postopt.json.
RunInspection open_run(const std::string& dir);

// "A:B" (inclusive), "A,B,C" or "A"; every index must be below n, else an error naming `what`
// and the valid range. Sorted, without duplicates.
std::vector<size_t> parse_index_set(const std::string& spec, size_t n, const std::string& what);

// The sequential alignment that fits worst: the chunk k maximizing rel_rmse / inlier_fraction
// (both say "disagrees": a large residual, few inliers); its pair is (k - 1, k). Throws when
// postopt.json is missing or records no alignment.
size_t worst_alignment(const RunInspection& run);

struct InspectSelection {
  std::vector<size_t> chunks;           // shown chunk slots, sorted
  std::vector<size_t> frames;           // empty: every frame of the shown chunks
  float conf_threshold = 0.1f;          // on sigmoid(logit), as the run's map
  bool edge_filter = true;
  size_t budget = 2000000;              // at most this many points (every k-th pixel)
  long long image_frame = -1;           // its input image in its frustum; -1: middle shown frame
  long long worst = -1;                 // the worst pair's later chunk, to name in the text
};

// The scene of a selection and the arrays behind it (alive as long as this object and until
// the next build).
class InspectScene {
 public:
  InspectScene() = default;
  InspectScene(const InspectScene&) = delete;  // scene() points into this object's arrays
  InspectScene& operator=(const InspectScene&) = delete;
  InspectScene(InspectScene&&) = default;      // vectors keep their buffers: scene() stays valid
  InspectScene& operator=(InspectScene&&) = default;
  // Throws ffvo::Error naming the chunk file (damaged, wrong size) or an empty selection.
  void build(const RunInspection& run, const InspectSelection& sel);
  const viewer::Scene& scene() const { return scene_; }
  size_t pixels_total() const { return pixels_total_; }  // before the budget and the filter
  size_t image_frame() const { return image_frame_; }
  size_t first_frame() const { return first_frame_; }    // the trajectory's pose 0

 private:
  viewer::Scene scene_;
  std::vector<float> xyz_, conf_;
  std::vector<uint8_t> rgb_, image_;
  std::vector<int32_t> frame_, chunk_;
  std::vector<double> traj_pos_, traj_rot_;
  size_t pixels_total_ = 0, image_frame_ = 0, first_frame_ = 0;
};

}  // namespace ffvo::cli
