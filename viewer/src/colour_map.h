// Per-point colours for the colour modes, computed on the CPU so the GPU needs only
// position + RGBA8 per point.
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "ffvo/viewer/render_options.h"
#include "ffvo/viewer/scene.h"

namespace ffvo::viewer {

// A perceptual-ish ramp (dark violet, blue, green, yellow, red) for t in [0, 1].
std::array<uint8_t, 3> ramp_colour(double t);

// The value range a mode maps onto the ramp: heights are the 1st-99th percentile (of up to
// a million evenly spaced samples), confidence [0, 1], frame [0, max frame].
struct ColourRange {
  double lo = 0, hi = 1;
  std::string unit;  // for the legend: "m", "", "frame"
};

// Throws ffvo::Error when the mode needs an attribute the points lack.
ColourRange colour_range(const Scene& s, ColourMode mode);
std::array<uint8_t, 3> point_colour(const Scene& s, ColourMode mode, const ColourRange& r,
                                    size_t i);

// One point's attributes, wherever it is stored (a Scene's arrays, a LOD node's records).
struct PointAttributes {
  const float* xyz;      // x y z
  const uint8_t* rgb;    // r g b, or null: the cloud has no colours
  double confidence;     // [0, 1]
  int32_t frame, chunk;
};
// Its colour in `mode` (what point_colour gives for a Scene's point i); `up` normalized.
std::array<uint8_t, 3> colour_of(ColourMode mode, const ColourRange& r, const Vec3& up, const PointAttributes& a);

// The height (along up) below which `fraction` of the points lie; the ground grid sits there.
double height_percentile(const Scene& s, double fraction);

}  // namespace ffvo::viewer
