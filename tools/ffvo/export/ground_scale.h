// Metric scale from the camera's height above the road. Monocular output has no scale, but a
// car's camera rides at a known height H above a road the point maps see. In every frame of a
// chunk the confident points below the camera (lower half of the image, y > 0 in camera axes)
// are fitted with a plane by RANSAC (normal within `max_tilt_deg` of the camera's down axis, so
// car sides, walls and kerb faces cannot win; inliers within `inlier_rel` of the plane's distance,
// so a 15 cm kerb or a sidewalk next to a 1.65 m camera is an outlier of the road), refined by
// least squares on the inliers. The frame's camera height is the plane's distance from the
// camera centre, in the chunk's units; the chunk's is the median over its usable frames. Chunks
// without enough usable frames (no road in view, a wall, a queue of cars) are reported and left
// out; the drive's scale is H over the median of the usable chunks' heights in world units.
#pragma once
#include <cstdint>
#include <vector>

#include "intrinsics.h"  // PointMapsView
#include "ffvo/runtime/json.h"

namespace ffvo::exporter {

struct GroundOptions {
  double conf_threshold = 0.1;   // sigmoid(logit) above this (the run's --conf)
  double max_tilt_deg = 25;      // road normal vs the camera's y (down) axis
  double inlier_rel = 0.04;      // inlier band: this fraction of the camera height
  int ransac_iterations = 200;
  size_t max_samples = 4000;     // candidate points per frame (a regular subsample)
  size_t min_inliers = 150;
  double min_inlier_fraction = 0.25;
  double min_usable_frames = 0.25;  // fraction of a chunk's frames with a road
};

struct FramePlane {
  bool ok = false;
  double height = 0;          // camera centre to the plane, chunk units
  double tilt_deg = 0;        // plane normal vs the camera's down axis
  size_t candidates = 0, inliers = 0;
};

// One frame (`frame` indexes maps.frames).
FramePlane fit_ground_plane(const PointMapsView& maps, size_t frame, const GroundOptions& opt);

struct ChunkHeight {
  bool ok = false;
  double height = 0;          // median over usable frames, chunk units
  double spread = 0;          // MAD of the frames' heights / height
  size_t frames = 0, usable_frames = 0;
};
ChunkHeight chunk_camera_height(const PointMapsView& maps, const GroundOptions& opt);

struct MetricScale {
  double factor = 1;          // multiply world coordinates by this to get metres
  double camera_height_m = 0;
  size_t chunks = 0, usable_chunks = 0;
  std::vector<int64_t> chunks_without_road;
  Json report;                // per chunk: height (chunk and world units), frames used, usable
};
// heights[k] of chunk k in its own units, chunk_scale[k] its chunk-to-world scale. Throws
// ffvo::Error when no chunk is usable or H <= 0.
MetricScale metric_scale(const std::vector<ChunkHeight>& heights, const std::vector<double>& chunk_scale,
                         double camera_height_m);

}  // namespace ffvo::exporter
