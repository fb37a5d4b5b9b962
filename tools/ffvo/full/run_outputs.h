// What `ffvo run` writes from the pipeline's result besides the poses: metrics against ground
// truth (evo-style APE / RPE) and the top-down render of the map with the trajectories.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/map/cloud.h"
#include "ffvo/postopt/sim3.h"
#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/runtime/json.h"

namespace ffvo::cli {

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
