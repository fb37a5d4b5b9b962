// Which pixels of a point map become map points: pi3's example keeps a pixel when
// sigmoid(conf) > 0.1 and it is not on a geometry edge (spec/pi3.md section 11).
#pragma once
#include <cstdint>
#include <vector>

#include "ffvo/map/point_map.h"

namespace ffvo::map {

struct FilterOptions {
  float conf_threshold = 0.1f;   // on sigmoid(logit); a pixel is kept when strictly above
  bool edge_filter = true;       // drop depth/normal edges
  float edge_rtol = 0.03f;       // relative depth jump over a 3x3 window
  float normal_tol_deg = 5.0f;   // normal discontinuity angle over a 3x3 window
};

float sigmoid(float logit);

// 1 where the pixel is on an edge: (3x3 max - 3x3 min of depth) / depth > rtol AND the angle
// between the pixel's normal and a 3x3 neighbour's (max-pooled) exceeds tol. Normals come from
// the cross products of the 4-neighbour differences of the local points.
std::vector<uint8_t> depth_normal_edge(const PointMapView& m, float rtol, float normal_tol_deg);

// 1 for pixels to keep: confidence above the threshold, finite positive depth, not an edge.
std::vector<uint8_t> keep_mask(const PointMapView& m, const FilterOptions& opt);

}  // namespace ffvo::map
