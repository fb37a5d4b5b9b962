// Rotation outputs of the camera heads, in double internally, f32 out.
#pragma once
#include <array>

namespace ffvo::model {

using Mat3 = std::array<double, 9>;     // row-major
using Pose = std::array<float, 16>;     // row-major 4x4, camera-to-world

// Singular value decomposition m = u · diag(s) · vᵀ of a 3x3 matrix (one-sided Jacobi,
// s descending, u and v orthogonal). Accurate to a few ulps of double.
void svd3(const Mat3& m, Mat3* u, std::array<double, 3>* s, Mat3* v);

// pi3: r9 row-major, each row normalised (÷ max(‖row‖, 1e-12)), then the closest rotation
// u · diag(1, 1, det(u vᵀ)) · vᵀ.
Mat3 rot9_to_so3(const float* r9);
// FFVO: [a1, a2] (first two columns) -> Gram–Schmidt, b3 = b1 × b2, R = [b1 b2 b3].
Mat3 rot6_to_so3(const float* r6);

Pose make_pose(const Mat3& r, const float* t);

// X_world = R · X_local + t for n points (xyz interleaved); out may alias local.
void transform_points(const Pose& pose, const float* local, float* out, long n);

}  // namespace ffvo::model
