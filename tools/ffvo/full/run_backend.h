// The back half of `ffvo run` (and of `ffvo postopt`-style re-runs from a chunk folder): the
// Sim(3) post-optimization over the stored chunks, the fused global cloud, and the outputs
// built from them (poses, map, top-down render, metrics).
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ffvo/map/cloud.h"
#include "ffvo/map/point_filter.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/post_optimizer.h"
#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/runtime/json.h"

namespace ffvo::cli {

// Aligns the sequential chunks of `store` in order, closes loops (re-running the network
// through `runner`, which may be empty: loops are then skipped), solves the pose graph.
struct BackendResult {
  postopt::Trajectory poses;            // one per frame, camera-to-world, chunk-0 gauge
  std::vector<postopt::Sim3> chunk_to_world;
  Json report;
};
BackendResult run_postopt(const postopt::ChunkStore& store, const postopt::PostoptOptions& opt,
                          postopt::LoopRunner runner);

// Fuses every frame once, from the chunk whose centre it is nearest, moved into the world by
// that chunk's Sim(3). voxel <= 0 picks 1/100 of the median depth of the first chunk.
struct FusionResult {
  map::Cloud cloud;
  double voxel = 0;
  size_t voxels = 0, frames = 0;
  double memory_mib = 0;
};
FusionResult fuse_map(const postopt::ChunkStore& store, const std::vector<postopt::Sim3>& chunk_to_world,
                      double voxel, const map::FilterOptions& filter);

// Ground truth for the selected frames: gt_index[i] is the source frame of estimate frame i.
// Throws naming the file when the ground truth is shorter than the input.
postopt::Trajectory select_ground_truth(const postopt::Trajectory& gt, const std::vector<int64_t>& gt_index,
                                        const std::string& gt_path);

// evo-style APE (Sim(3) Umeyama) and RPE (delta 1 frame); est and gt have equal length.
Json trajectory_metrics(const postopt::Trajectory& est, const postopt::Trajectory& gt);

// Top-down orthographic render of the cloud with the estimate (and ground truth when given),
// offscreen. The estimate and cloud are first moved by `to_gt` (identity without ground truth).
void render_top_down(const std::string& path, const map::Cloud& cloud, const postopt::Trajectory& est,
                     const postopt::Trajectory* gt, const postopt::Sim3& to_gt, int width, int height,
                     bool metric = false);  // metric: the scale bar says metres

}  // namespace ffvo::cli
