#include "colour_map.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ffvo/runtime/error.h"
#include "ffvo/viewer/palette.h"

namespace ffvo::viewer {

std::array<uint8_t, 3> ramp_colour(double t) {
  static const double keys[5][3] = {
      {60, 20, 110}, {30, 110, 235}, {40, 205, 120}, {245, 205, 40}, {220, 45, 35}};
  if (!(t >= 0)) t = 0;  // NaN too
  if (t > 1) t = 1;
  const double x = t * 4;
  const int k = std::min(3, int(x));
  const double f = x - k;
  std::array<uint8_t, 3> c;
  for (int a = 0; a < 3; ++a) c[a] = uint8_t(std::lround(keys[k][a] + (keys[k + 1][a] - keys[k][a]) * f));
  return c;
}

double height_percentile(const Scene& s, double fraction) {
  const size_t n = s.points.count;
  if (n == 0) return 0;
  const size_t step = std::max<size_t>(1, n / 1000000);
  std::vector<float> h;
  h.reserve(n / step + 1);
  const Vec3 up = normalized(s.up);
  for (size_t i = 0; i < n; i += step) {
    const float* p = s.points.xyz + i * 3;
    h.push_back(float(p[0] * up.x + p[1] * up.y + p[2] * up.z));
  }
  const size_t k = std::min(h.size() - 1, size_t(fraction * double(h.size())));
  std::nth_element(h.begin(), h.begin() + long(k), h.end());
  return h[k];
}

ColourRange colour_range(const Scene& s, ColourMode mode) {
  ColourRange r;
  switch (mode) {
    case ColourMode::kRgb:
    case ColourMode::kMono:
      break;
    case ColourMode::kChunk:
      if (s.points.count && !s.points.chunk)
        throw Error("colour by chunk: the points carry no chunk index");
      break;
    case ColourMode::kHeight:
      r.lo = height_percentile(s, 0.01);
      r.hi = height_percentile(s, 0.99);
      if (r.hi <= r.lo) r.hi = r.lo + 1;
      r.unit = "m";
      break;
    case ColourMode::kConfidence:
      if (s.points.count && !s.points.confidence)
        throw Error("colour by confidence: the points carry no confidence");
      break;
    case ColourMode::kFrame: {
      if (s.points.count && !s.points.frame)
        throw Error("colour by frame: the points carry no frame index");
      int32_t hi = 0;
      for (size_t i = 0; i < s.points.count; ++i) hi = std::max(hi, s.points.frame[i]);
      r.hi = std::max(1, hi);
      r.unit = "frame";
      break;
    }
  }
  return r;
}

std::array<uint8_t, 3> colour_of(ColourMode mode, const ColourRange& r, const Vec3& up, const PointAttributes& a) {
  switch (mode) {
    case ColourMode::kRgb:
      if (!a.rgb) return {{180, 180, 180}};
      return {{a.rgb[0], a.rgb[1], a.rgb[2]}};
    case ColourMode::kHeight: {
      const double h = a.xyz[0] * up.x + a.xyz[1] * up.y + a.xyz[2] * up.z;
      return ramp_colour((h - r.lo) / (r.hi - r.lo));
    }
    case ColourMode::kConfidence:
      return ramp_colour(a.confidence);
    case ColourMode::kFrame:
      return ramp_colour(double(a.frame) / r.hi);
    case ColourMode::kMono:
      return {{200, 200, 200}};
    case ColourMode::kChunk:
      return palette_colour(size_t(std::max(0, a.chunk)));
  }
  return {{0, 0, 0}};
}

std::array<uint8_t, 3> point_colour(const Scene& s, ColourMode mode, const ColourRange& r,
                                    size_t i) {
  const PointsView& p = s.points;
  return colour_of(mode, r, s.up,
                   {p.xyz + i * 3, p.rgb ? p.rgb + i * 3 : nullptr, p.confidence ? double(p.confidence[i]) : 0.0,
                    p.frame ? p.frame[i] : 0, p.chunk ? p.chunk[i] : 0});
}

}  // namespace ffvo::viewer
