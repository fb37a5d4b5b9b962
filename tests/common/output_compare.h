// Comparing two model outputs (tests of precisions and of the shipped model): point-map
// correlation and the rotation angle between two camera-to-world poses.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "ffvo/model/model.h"

namespace ffvo::test_compare {

// Pearson correlation of two equally long arrays.
inline double correlation(const std::vector<float>& a, const std::vector<float>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) { ma += a[i]; mb += b[i]; }
  ma /= double(a.size());
  mb /= double(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    double x = a[i] - ma, y = b[i] - mb;
    sab += x * y; saa += x * x; sbb += y * y;
  }
  return sab / std::sqrt(saa * sbb);
}

// Angle of Ra^T Rb in degrees (poses are row-major 4x4).
inline double rotation_error_deg(const model::Pose& a, const model::Pose& b) {
  double tr = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) tr += double(a[4 * k + i]) * b[4 * k + i];
  return std::acos(std::max(-1.0, std::min(1.0, (tr - 1) / 2))) * 180.0 / M_PI;
}

}  // namespace ffvo::test_compare
