#include "ffvo/viewer/vec.h"

namespace ffvo::viewer {

Mat4 identity4() {
  Mat4 m{};
  m[0] = m[5] = m[10] = m[15] = 1;
  return m;
}

Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  return r;
}

std::array<double, 4> transform(const Mat4& m, Vec3 p) {
  std::array<double, 4> r;
  for (int row = 0; row < 4; ++row)
    r[row] = m[row] * p.x + m[4 + row] * p.y + m[8 + row] * p.z + m[12 + row];
  return r;
}

}  // namespace ffvo::viewer
