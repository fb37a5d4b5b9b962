// The scene's own scale, robust to outliers, for framing views and sizing what is drawn in
// them. A monocular run has no metric scale (a KITTI clip may span 0.5 units), and a few stray
// points far off must not shrink the content to a dot: bounds come from percentiles of the
// points (the trajectory's poses are all kept), sizes from the trajectory's own step length.
#pragma once
#include <cstddef>

#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/scene.h"
#include "ffvo/viewer/vec.h"

namespace ffvo::viewer {

struct Bounds1 {
  double lo = 0, hi = 0;
  bool valid = false;
  double mid() const { return 0.5 * (lo + hi); }
  double size() const { return hi - lo; }
};

// Bounds of dot(p, axis) over the content: the [q, 1-q] percentiles of the points (a sample of
// at most ~200k) joined with every trajectory pose. Invalid when the scene is empty.
Bounds1 robust_bounds(const Scene& s, Vec3 axis, double q = 0.02);

// The length that sets a view's scale: ten times the median step between consecutive poses of
// the first trajectory (about 10 m on a 10 Hz drive), else 1/20 of the robust diagonal of the
// content, else 1.
double scene_unit(const Scene& s);

// The robust diagonal of the content (world x, y, z percentile bounds); 0 when empty.
double robust_extent(const Scene& s);

// A point size in pixels that closes the gaps between a cloud's points in this view: from how
// many of `drawn` points land in each occupied 8x8-pixel cell of the image (a sample of the
// points is projected), 1 for a dense cloud, up to `max_size` for a sparse one.
float auto_point_size(const Scene& s, const Camera& c, size_t drawn, float max_size = 6);

}  // namespace ffvo::viewer
