// The bridge between a finished `ffvo run` folder and the exports: what the run records for
// them (run_frames.json: frame names, image sizes, chunk-to-world transforms, units;
// intrinsics.json), the per-chunk analyses the run performs (focal length, camera height), and
// the COLMAP model built from it all, written as RUN/sparse/0 (or OUT/sparse/0).
#pragma once
#include <string>
#include <vector>

#include "colmap_model.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/sim3.h"
#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/runtime/json.h"
#include "ground_scale.h"
#include "intrinsics.h"

namespace ffvo::exporter {

// The file helpers the exports share.
bool path_exists(const std::string& p);
std::string real_path(const std::string& p);  // p itself when it cannot be resolved
// Refuses (ffvo::Error naming out_dir) an export target that holds another run (its
// manifest.json): an export goes into an empty folder or the run's own.
void check_export_target(const std::string& run_dir, const std::string& out_dir);

// run_frames.json.
struct RunFrames {
  std::string image_dir;                 // the folder image names are relative to ("" for a video)
  std::vector<std::string> names;        // one per frame, relative to image_dir
  int input_width = 0, input_height = 0;  // the input frames
  int net_width = 0, net_height = 0;      // the point maps
  double conf_threshold = 0.1;            // the run's --conf
  bool metric = false;                    // world units are metres (--camera-height)
  std::vector<postopt::Sim3> chunk_to_world;  // sequential chunk k -> world (final, scaled)
};
Json run_frames_json(const RunFrames& f);
RunFrames read_run_frames(const std::string& path);

// Which sequential chunk each frame's points come from: the chunk whose centre is nearest
// (the same rule as map fusion, so overlaps are used once). Result: frame -> chunk slot.
std::vector<size_t> frame_home_chunk(const postopt::ChunkStore& store, size_t n_frames);

// Per-chunk analyses over the stored point maps (one pass over the chunks).
struct ChunkAnalysis {
  std::vector<FocalEstimate> focal;      // at the point-map resolution
  std::vector<ChunkHeight> heights;      // empty unless asked for
};
ChunkAnalysis analyse_chunks(const postopt::ChunkStore& store, const FocalOptions& focal, const GroundOptions* ground);

// intrinsics.json: the drive's values at the input resolution (given, or the estimate), the
// drive estimate and each chunk's, each at the input resolution.
struct RunIntrinsics {
  Intrinsics used;                       // input resolution; width 0: none (no usable chunk, none given)
  bool given = false;
  std::string given_from;
  Intrinsics estimated;                  // input resolution (width 0 when no estimate)
  std::vector<FocalEstimate> chunks;     // network resolution
};
RunIntrinsics make_run_intrinsics(const std::vector<FocalEstimate>& chunks, int input_w, int input_h,
                                  const Intrinsics* given, const std::string& given_from);
Json run_intrinsics_json(const RunIntrinsics& r);
RunIntrinsics read_run_intrinsics(const std::string& path);

struct ColmapExportOptions {
  bool per_chunk_cameras = false;        // one camera per chunk instead of one for the drive
  int point_stride = 4;                  // every n-th point-map pixel in x and y
  bool text = false;                     // also the .txt files
  bool edge_filter = true;
};

// Builds the model of the run in `run_dir` (poses_kitti.txt, run_frames.json, intrinsics.json,
// chunks/), with `intrinsics` overriding the run's when given.
ColmapModel build_colmap_model(const std::string& run_dir, const ColmapExportOptions& opt,
                               const Intrinsics* intrinsics = nullptr);

// Writes OUT/sparse/0 from scratch in a temporary folder renamed into place. Refuses (ffvo::Error,
// nothing written) an OUT holding another run (its manifest.json) or an OUT/sparse/0 that is not
// an earlier export of this same run. Returns the model folder.
std::string write_colmap_export(const ColmapModel& m, const std::string& run_dir, const std::string& out_dir,
                                bool text);

}  // namespace ffvo::exporter
