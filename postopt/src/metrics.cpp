// evo-compatible APE / RPE. Each step mirrors evo's order of operations so that results agree
// to rounding (see docs/eval.md for the checked outputs).
#include "ffvo/postopt/metrics.h"

#include <algorithm>
#include <cmath>

#include "ffvo/postopt/umeyama.h"
#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

// evo's lie.relative_se3(a, b) = se3_inverse(a) @ b, where the inverse uses R^T.
Eigen::Matrix4d rigid_inverse(const Eigen::Matrix4d& T) {
  Eigen::Matrix4d o = Eigen::Matrix4d::Identity();
  o.topLeftCorner<3, 3>() = T.topLeftCorner<3, 3>().transpose();
  o.topRightCorner<3, 1>() = -(o.topLeftCorner<3, 3>() * T.topRightCorner<3, 1>());
  return o;
}

double pose_error(const Eigen::Matrix4d& E, PoseRelation r) {
  switch (r) {
    case PoseRelation::kTranslation: return E.topRightCorner<3, 1>().norm();
    case PoseRelation::kRotationAngleRad: return std::abs(evo_rotation_angle(E.topLeftCorner<3, 3>()));
    case PoseRelation::kRotationAngleDeg:
      return std::abs(evo_rotation_angle(E.topLeftCorner<3, 3>())) * 180.0 / M_PI;
    case PoseRelation::kFull: return (E - Eigen::Matrix4d::Identity()).norm();
    case PoseRelation::kRotationPart:
      return (E.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).norm();
  }
  return 0;
}

Trajectory subset(const Trajectory& t, const std::vector<size_t>& ids) {
  Trajectory o;
  for (size_t i : ids) {
    o.poses.push_back(t.poses[i]);
    if (t.has_timestamps()) o.timestamps.push_back(t.timestamps[i]);
  }
  return o;
}

}  // namespace

Alignment parse_alignment(const std::string& s) {
  if (s == "none") return Alignment::kNone;
  if (s == "se3") return Alignment::kSE3;
  if (s == "sim3") return Alignment::kSim3;
  if (s == "scale") return Alignment::kScaleOnly;
  throw Error("unknown alignment '" + s + "' (expected none, se3, sim3 or scale)");
}

PoseRelation parse_pose_relation(const std::string& s) {
  if (s == "trans" || s == "trans_part") return PoseRelation::kTranslation;
  if (s == "angle_deg") return PoseRelation::kRotationAngleDeg;
  if (s == "angle_rad") return PoseRelation::kRotationAngleRad;
  if (s == "full") return PoseRelation::kFull;
  if (s == "rot_part") return PoseRelation::kRotationPart;
  throw Error("unknown pose relation '" + s + "' (expected trans, angle_deg, angle_rad, full, rot_part)");
}

const char* alignment_name(Alignment a) {
  switch (a) {
    case Alignment::kNone: return "none";
    case Alignment::kSE3: return "se3";
    case Alignment::kSim3: return "sim3";
    case Alignment::kScaleOnly: return "scale";
  }
  return "?";
}

const char* pose_relation_name(PoseRelation r) {
  switch (r) {
    case PoseRelation::kTranslation: return "trans";
    case PoseRelation::kRotationAngleDeg: return "angle_deg";
    case PoseRelation::kRotationAngleRad: return "angle_rad";
    case PoseRelation::kFull: return "full";
    case PoseRelation::kRotationPart: return "rot_part";
  }
  return "?";
}

ErrorStats error_stats(const std::vector<double>& e) {
  if (e.empty()) throw Error("no errors to summarise (empty error array)");
  ErrorStats s;
  s.n = e.size();
  double sum = 0, sq = 0;
  for (double v : e) {
    sum += v;
    sq += v * v;
  }
  s.sse = sq;
  s.mean = sum / double(s.n);
  s.rmse = std::sqrt(sq / double(s.n));
  double var = 0;
  for (double v : e) var += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(var / double(s.n));
  std::vector<double> sorted = e;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  size_t m = s.n / 2;
  s.median = (s.n % 2) ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  return s;
}

std::pair<Trajectory, Trajectory> associate_by_time(const Trajectory& ref, const Trajectory& est,
                                                    double max_diff, double est_offset) {
  if (!ref.has_timestamps() || !est.has_timestamps())
    throw Error("timestamp association needs timestamps in both trajectories");
  check_trajectory(ref, "reference");
  check_trajectory(est, "estimate");
  // evo: the longer trajectory is searched for each stamp of the shorter; with equal lengths
  // the estimate is the shorter one.
  const bool est_longer = est.size() > ref.size();
  const Trajectory& shorter = est_longer ? ref : est;
  const Trajectory& longer = est_longer ? est : ref;
  const double long_offset = est_longer ? est_offset : -est_offset;
  std::vector<size_t> ids_short, ids_long;
  const std::vector<double>& ls = longer.timestamps;
  for (size_t i = 0; i < shorter.size(); ++i) {
    double stamp = shorter.timestamps[i];
    // Stamps are non-decreasing: binary search, then the nearest of the two neighbours, taking
    // the first index among equal differences (numpy argmin).
    auto it = std::lower_bound(ls.begin(), ls.end(), stamp - long_offset);
    size_t best = ls.size();
    double best_diff = INFINITY;
    auto consider = [&](size_t j) {
      double d = std::abs((ls[j] + long_offset) - stamp);
      if (d < best_diff || (d == best_diff && j < best)) {
        best_diff = d;
        best = j;
      }
    };
    size_t k = size_t(it - ls.begin());
    // Equal stamps in the longer list: lower_bound lands on the first of a run; check the
    // element before it, and walk back over a run of equal stamps so argmin's first index wins.
    if (k < ls.size()) consider(k);
    if (k + 1 < ls.size()) consider(k + 1);  // guards against rounding in the offset shift
    if (k > 0) {
      size_t j = k - 1;
      while (j > 0 && ls[j - 1] == ls[j]) --j;
      consider(j);
    }
    if (best < ls.size() && best_diff <= max_diff) {
      ids_short.push_back(i);
      ids_long.push_back(best);
    }
  }
  if (ids_short.empty())
    throw Error("found no matching timestamps between the reference and the estimate with max. "
                "time diff " + std::to_string(max_diff) + " s and offset " +
                std::to_string(est_offset) + " s");
  Trajectory s = subset(shorter, ids_short), l = subset(longer, ids_long);
  return est_longer ? std::make_pair(s, l) : std::make_pair(l, s);
}

Sim3 alignment_transform(const Trajectory& est, const Trajectory& ref, Alignment a, size_t n_first) {
  if (est.size() != ref.size())
    throw Error("alignment needs equal pose counts: estimate " + std::to_string(est.size()) +
                ", reference " + std::to_string(ref.size()));
  if (a == Alignment::kNone) return Sim3::identity();
  size_t n = (n_first > 0 && n_first < est.size()) ? n_first : est.size();
  std::vector<Eigen::Vector3d> p(n), q(n);
  for (size_t i = 0; i < n; ++i) {
    p[i] = est.position(i);
    q[i] = ref.position(i);
  }
  Sim3 S = umeyama(p, q, {}, a != Alignment::kSE3);
  if (a == Alignment::kScaleOnly) {
    S.R.setIdentity();
    S.t.setZero();
  }
  return S;
}

Trajectory apply_alignment(const Trajectory& est, const Sim3& S) {
  Trajectory out = est;
  for (auto& p : out.poses) {
    Eigen::Matrix4d m = p.matrix();
    m.topRightCorner<3, 1>() *= S.s;
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = S.R;
    T.topRightCorner<3, 1>() = S.t;
    p.matrix() = T * m;
  }
  return out;
}

std::vector<double> ape_errors(const Trajectory& ref, const Trajectory& est, PoseRelation r) {
  if (ref.size() != est.size())
    throw Error("APE needs equal pose counts: reference " + std::to_string(ref.size()) +
                ", estimate " + std::to_string(est.size()));
  std::vector<double> e(est.size());
  for (size_t i = 0; i < est.size(); ++i) {
    if (r == PoseRelation::kTranslation) {
      e[i] = (est.position(i) - ref.position(i)).norm();
    } else {
      e[i] = pose_error(rigid_inverse(est.poses[i].matrix()) * ref.poses[i].matrix(), r);
    }
  }
  return e;
}

IdPairs rpe_pairs(const Trajectory& t, double delta, DeltaUnit unit, bool all_pairs, double rel_tol) {
  IdPairs pairs;
  const size_t n = t.size();
  if (!(delta > 0)) throw Error("RPE delta must be positive");
  if (unit == DeltaUnit::kFrames) {
    if (delta != std::floor(delta)) throw Error("RPE delta in frames must be an integer");
    size_t d = size_t(delta);
    if (all_pairs) {
      for (size_t i = 0; i + d < n; ++i) pairs.emplace_back(i, i + d);
    } else {
      for (size_t i = 0; i + d < n; i += d) pairs.emplace_back(i, i + d);
    }
  } else if (!all_pairs) {
    std::vector<size_t> ids;
    double path = 0;
    for (size_t i = 0; i < n; ++i) {
      if (i > 0) path += (t.position(i) - t.position(i - 1)).norm();
      if (path >= delta) {
        ids.push_back(i);
        path = 0;
      }
    }
    for (size_t k = 0; k + 1 < ids.size(); ++k) pairs.emplace_back(ids[k], ids[k + 1]);
  } else {
    std::vector<double> acc(n, 0.0);
    for (size_t i = 1; i < n; ++i) acc[i] = acc[i - 1] + (t.position(i) - t.position(i - 1)).norm();
    const double tol = delta * rel_tol;
    for (size_t i = 0; i + 1 < n; ++i) {
      size_t best = i + 1;
      double best_d = INFINITY;
      for (size_t j = i + 1; j < n; ++j) {  // argmin: the first minimum wins
        double d = std::abs((acc[j] - acc[i]) - delta);
        if (d < best_d) {
          best_d = d;
          best = j;
        }
        if (acc[j] - acc[i] > delta + tol && d > best_d) break;  // distances only grow
      }
      if (best_d <= tol) pairs.emplace_back(i, best);
    }
  }
  if (pairs.empty())
    throw Error("RPE delta " + std::to_string(delta) + (unit == DeltaUnit::kFrames ? " frames" : " m") +
                " produced no pose pairs (trajectory of " + std::to_string(n) + " poses too short?)");
  return pairs;
}

std::vector<double> rpe_errors(const Trajectory& ref, const Trajectory& est, const IdPairs& pairs,
                               PoseRelation r) {
  if (ref.size() != est.size())
    throw Error("RPE needs equal pose counts: reference " + std::to_string(ref.size()) +
                ", estimate " + std::to_string(est.size()));
  std::vector<double> e;
  e.reserve(pairs.size());
  for (auto [i, j] : pairs) {
    Eigen::Matrix4d q = rigid_inverse(ref.poses[i].matrix()) * ref.poses[j].matrix();
    Eigen::Matrix4d p = rigid_inverse(est.poses[i].matrix()) * est.poses[j].matrix();
    e.push_back(pose_error(rigid_inverse(q) * p, r));
  }
  return e;
}

double evo_rotation_angle(const Eigen::Matrix3d& m) {
  // scipy's from_matrix: the largest of (m00, m11, m22, trace) picks the stable formula, then
  // the quaternion is normalised; as_rotvec's angle is 2 atan2(|v|, |w|).
  double dec[4] = {m(0, 0), m(1, 1), m(2, 2), m.trace()};
  int c = int(std::max_element(dec, dec + 4) - dec);
  double q[4];  // x y z w
  if (c != 3) {
    int i = c, j = (i + 1) % 3, k = (j + 1) % 3;
    q[i] = 1 - dec[3] + 2 * m(i, i);
    q[j] = m(j, i) + m(i, j);
    q[k] = m(k, i) + m(i, k);
    q[3] = m(k, j) - m(j, k);
  } else {
    q[0] = m(2, 1) - m(1, 2);
    q[1] = m(0, 2) - m(2, 0);
    q[2] = m(1, 0) - m(0, 1);
    q[3] = 1 + dec[3];
  }
  double nrm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  double v = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) / nrm;
  return 2 * std::atan2(v, std::abs(q[3]) / nrm);
}

double path_length(const Trajectory& t) {
  double L = 0;
  for (size_t i = 1; i < t.size(); ++i) L += (t.position(i) - t.position(i - 1)).norm();
  return L;
}

Json error_stats_json(const ErrorStats& s) {
  Json j = Json::object();
  j["n"] = (unsigned long long)s.n;
  j["rmse"] = s.rmse;
  j["mean"] = s.mean;
  j["median"] = s.median;
  j["std"] = s.std;
  j["min"] = s.min;
  j["max"] = s.max;
  j["sse"] = s.sse;
  return j;
}

}  // namespace ffvo::postopt
