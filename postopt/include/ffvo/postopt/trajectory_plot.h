// A top-down PNG plot of trajectories (estimate vs ground truth): anti-aliased polylines on a
// white canvas with a light metric grid, a start marker and a scale bar labelled in metres.
// Deliberately tiny (libpng + a line rasterizer): postopt must not depend on the viewer.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/postopt/trajectory_io.h"

namespace ffvo::postopt {

enum class PlotPlane { kAuto, kXY, kXZ, kYZ };
PlotPlane parse_plot_plane(const std::string& s);  // auto | xy | xz | yz

struct PlotSeries {
  std::vector<Eigen::Vector2d> xy;
  uint8_t r = 0, g = 0, b = 0;
  double width_px = 2.0;
};

// kAuto picks the two axes with the largest extent of `reference` (KITTI: x and z).
std::vector<Eigen::Vector2d> project_top_down(const Trajectory& t, PlotPlane plane,
                                              const Trajectory* reference = nullptr);

// Square image of `size_px`, equal scale on both axes, all series fitted with a margin.
// Written through ffvo::AtomicFile. Throws when there is nothing to draw.
void write_trajectory_plot(const std::string& path, const std::vector<PlotSeries>& series,
                           int size_px = 900);

// Ground truth (grey), the odometry of chained chunk alignments (orange) and the optimized
// poses (blue), both Sim(3)-aligned to the ground truth: what post-optimization changed.
void write_postopt_plot(const std::string& path, const Trajectory& gt, const Trajectory& odometry,
                        const Trajectory& optimized);

}  // namespace ffvo::postopt
