// Small double-precision vector and 4x4 matrix types for cameras (column-major, like GL).
#pragma once
#include <array>
#include <cmath>

namespace ffvo::viewer {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(Vec3 a) {
  const double n = norm(a);
  return n > 0 ? a * (1.0 / n) : a;
}

// Column-major: m[col * 4 + row].
using Mat4 = std::array<double, 16>;
Mat4 identity4();
Mat4 operator*(const Mat4& a, const Mat4& b);
// Applies m to (p, 1); returns clip coordinates x, y, z, w.
std::array<double, 4> transform(const Mat4& m, Vec3 p);

}  // namespace ffvo::viewer
