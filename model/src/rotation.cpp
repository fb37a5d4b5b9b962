// 3x3 SVD (one-sided Jacobi), SO(3) projections and pose application.
#include "ffvo/model/rotation.h"

#include <algorithm>
#include <cmath>

namespace ffvo::model {
namespace {

double det3(const Mat3& a) {
  return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
         a[2] * (a[3] * a[7] - a[4] * a[6]);
}

void cross(const double* a, const double* b, double* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

}  // namespace

void svd3(const Mat3& m, Mat3* u_out, std::array<double, 3>* s_out, Mat3* v_out) {
  // Columns of a are rotated until mutually orthogonal: a = m·v = u·diag(s).
  double a[3][3], v[3][3];  // a[col][row], v[col][row]
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      a[c][r] = m[r * 3 + c];
      v[c][r] = r == c ? 1.0 : 0.0;
    }
  for (int sweep = 0; sweep < 60; ++sweep) {
    double off = 0.0;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        double alpha = 0, beta = 0, gamma = 0;
        for (int r = 0; r < 3; ++r) {
          alpha += a[p][r] * a[p][r];
          beta += a[q][r] * a[q][r];
          gamma += a[p][r] * a[q][r];
        }
        if (gamma == 0.0) continue;
        off = std::max(off, std::fabs(gamma) / std::sqrt(alpha * beta + 1e-300));
        double zeta = (beta - alpha) / (2.0 * gamma);
        double t = std::copysign(1.0, zeta) / (std::fabs(zeta) + std::sqrt(1.0 + zeta * zeta));
        double c = 1.0 / std::sqrt(1.0 + t * t), s = c * t;
        for (int r = 0; r < 3; ++r) {
          double ap = a[p][r], aq = a[q][r];
          a[p][r] = c * ap - s * aq;
          a[q][r] = s * ap + c * aq;
          double vp = v[p][r], vq = v[q][r];
          v[p][r] = c * vp - s * vq;
          v[q][r] = s * vp + c * vq;
        }
      }
    if (off < 1e-15) break;
  }
  double sv[3];
  for (int c = 0; c < 3; ++c)
    sv[c] = std::sqrt(a[c][0] * a[c][0] + a[c][1] * a[c][1] + a[c][2] * a[c][2]);
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int x, int y) { return sv[x] > sv[y]; });
  double u[3][3], vv[3][3];
  for (int i = 0; i < 3; ++i) {
    int c = order[i];
    (*s_out)[i] = sv[c];
    for (int r = 0; r < 3; ++r) {
      u[i][r] = sv[c] > 0 ? a[c][r] / sv[c] : 0.0;
      vv[i][r] = v[c][r];
    }
  }
  // Rank-deficient inputs: complete u to an orthonormal basis.
  const double tiny = 1e-300;
  if (sv[order[0]] <= tiny) {
    for (int i = 0; i < 3; ++i)
      for (int r = 0; r < 3; ++r) u[i][r] = vv[i][r];
  } else {
    if (sv[order[1]] <= 1e-14 * sv[order[0]]) {
      // any unit vector orthogonal to u0
      double e[3] = {0, 0, 0};
      int k = std::fabs(u[0][0]) < 0.6 ? 0 : (std::fabs(u[0][1]) < 0.6 ? 1 : 2);
      e[k] = 1.0;
      cross(u[0], e, u[1]);
      double n = std::sqrt(u[1][0] * u[1][0] + u[1][1] * u[1][1] + u[1][2] * u[1][2]);
      for (int r = 0; r < 3; ++r) u[1][r] /= n;
    }
    if (sv[order[2]] <= 1e-14 * sv[order[0]]) cross(u[0], u[1], u[2]);
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      (*u_out)[r * 3 + c] = u[c][r];
      (*v_out)[r * 3 + c] = vv[c][r];
    }
}

Mat3 rot9_to_so3(const float* r9) {
  Mat3 m;
  for (int i = 0; i < 3; ++i) {
    double n = 0;
    for (int j = 0; j < 3; ++j) n += double(r9[3 * i + j]) * r9[3 * i + j];
    n = std::max(std::sqrt(n), 1e-12);
    for (int j = 0; j < 3; ++j) m[3 * i + j] = r9[3 * i + j] / n;
  }
  Mat3 u, v;
  std::array<double, 3> s;
  svd3(m, &u, &s, &v);
  double d = det3(u) * det3(v);  // det(u vᵀ)
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r[3 * i + j] = u[3 * i + 0] * v[3 * j + 0] + u[3 * i + 1] * v[3 * j + 1] +
                     d * u[3 * i + 2] * v[3 * j + 2];
  return r;
}

Mat3 rot6_to_so3(const float* r6) {
  double a1[3] = {r6[0], r6[1], r6[2]}, a2[3] = {r6[3], r6[4], r6[5]};
  double n1 = std::max(std::sqrt(a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2]), 1e-12);
  double b1[3] = {a1[0] / n1, a1[1] / n1, a1[2] / n1};
  double dot = b1[0] * a2[0] + b1[1] * a2[1] + b1[2] * a2[2];
  double u[3] = {a2[0] - dot * b1[0], a2[1] - dot * b1[1], a2[2] - dot * b1[2]};
  double n2 = std::max(std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]), 1e-12);
  double b2[3] = {u[0] / n2, u[1] / n2, u[2] / n2};
  double b3[3];
  cross(b1, b2, b3);
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    r[3 * i + 0] = b1[i];
    r[3 * i + 1] = b2[i];
    r[3 * i + 2] = b3[i];
  }
  return r;
}

Pose make_pose(const Mat3& r, const float* t) {
  Pose p{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p[4 * i + j] = float(r[3 * i + j]);
    p[4 * i + 3] = t[i];
  }
  p[15] = 1.0f;
  return p;
}

void transform_points(const Pose& pose, const float* local, float* out, long n) {
  for (long i = 0; i < n; ++i) {
    float x = local[3 * i], y = local[3 * i + 1], z = local[3 * i + 2];
    for (int r = 0; r < 3; ++r)
      out[3 * i + r] = pose[4 * r] * x + pose[4 * r + 1] * y + pose[4 * r + 2] * z + pose[4 * r + 3];
  }
}

}  // namespace ffvo::model
