#include "ffvo/synth/trajectory.h"

#include <algorithm>
#include <cmath>

#include "ffvo/runtime/error.h"

namespace ffvo::synth {

namespace {

// A smooth random signal: a sum of three sinusoids, `amplitude` in total.
struct Wobble {
  double amp[3], freq[3], phase[3];
  Wobble(Rng& rng, double amplitude, double f_lo, double f_hi) {
    for (int k = 0; k < 3; ++k) {
      amp[k] = amplitude / 3.0 * rng.uniform(0.5, 1.5);
      freq[k] = rng.uniform(f_lo, f_hi);
      phase[k] = rng.uniform(0, 2 * M_PI);
    }
  }
  double operator()(double t) const {
    double s = 0;
    for (int k = 0; k < 3; ++k) s += amp[k] * std::sin(2 * M_PI * freq[k] * t + phase[k]);
    return s;
  }
};

constexpr double kAccel = 1.5, kDecel = 2.5, kLateral = 2.2;  // m/s^2

}  // namespace

double required_path_length(int frames, double fps) { return kMaxSpeed * frames / fps + 60.0; }

DriveStyle route_drive_style(RouteKind kind) {
  DriveStyle d;
  if (is_revisit_route(kind)) {
    d.slow_share = 0;
    d.cruise_lo = 8.0;
    d.cruise_hi = 11.0;
    d.stop_at_turn = 0.1;
    d.stop_straight = 0.05;
    d.traffic = 0;
  }
  return d;
}

Trajectory make_trajectory(const CarPath& path, const CityLayout& city, int frames, double fps,
                           Rng& rng, const DriveStyle& style) {
  if (frames <= 0) throw Error("synth: frame count must be positive");
  if (!(fps > 0 && fps <= 1000)) throw Error("synth: fps must be in (0, 1000]");
  const auto& S = path.samples;
  const size_t N = S.size();
  if (N < 2) throw Error("synth: car path too short");

  // Speed limits per sample.
  int edges = S.back().edge + 1;
  std::vector<double> cruise(static_cast<size_t>(edges));
  for (auto& c : cruise) c = rng.chance(style.slow_share) ? rng.uniform(3.0, 6.0) : rng.uniform(style.cruise_lo, style.cruise_hi);
  std::vector<double> v(N), dwell(N, 0.0);
  for (size_t i = 0; i < N; ++i)
    v[i] = std::min(cruise[size_t(S[i].edge)], std::sqrt(kLateral / std::max(1e-4, std::fabs(S[i].curvature))));
  auto stop_at = [&](double s, double wait) {
    if (s < 10 || s > path.length() - 5) return;
    size_t i = size_t(std::lower_bound(S.begin(), S.end(), s,
                                       [](const PathSample& p, double x) { return p.s < x; }) -
                      S.begin());
    i = std::min(i, N - 1);
    v[i] = 0;
    dwell[i] += wait;
  };
  for (size_t k = 0; k < path.node_s.size(); ++k)
    if (rng.chance(path.node_turns[k] ? style.stop_at_turn : style.stop_straight))
      stop_at(path.node_s[k] - city.half_width() - 4.0, rng.uniform(0.5, 4.0));
  for (int e = 0; e < edges; ++e)
    if (rng.chance(style.traffic)) {  // stop-and-go in traffic somewhere along the street
      double lo = 1e30, hi = -1e30;
      for (const auto& p : S)
        if (p.edge == e) lo = std::min(lo, p.s), hi = std::max(hi, p.s);
      if (hi - lo > 30) stop_at(rng.uniform(lo + 10, hi - 10), rng.uniform(0.3, 2.5));
    }
  if (rng.chance(0.5)) v[0] = 0;  // start from rest
  for (size_t i = N - 1; i-- > 0;)
    v[i] = std::min(v[i], std::sqrt(v[i + 1] * v[i + 1] + 2 * kDecel * (S[i + 1].s - S[i].s)));
  for (size_t i = 1; i < N; ++i)
    v[i] = std::min(v[i], std::sqrt(v[i - 1] * v[i - 1] + 2 * kAccel * (S[i].s - S[i - 1].s)));

  // Time at each sample (a stop adds its dwell as a second entry at the same s).
  std::vector<double> ts, ss;
  double t = 0;
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) {
      double vs = v[i] + v[i - 1];
      t += (S[i].s - S[i - 1].s) * 2.0 / std::max(vs, 0.05);
    }
    ts.push_back(t);
    ss.push_back(S[i].s);
    if (dwell[i] > 0) {
      t += dwell[i];
      ts.push_back(t);
      ss.push_back(S[i].s);
    }
  }
  auto s_at = [&](double time) {
    if (time >= ts.back()) throw Error("synth: car path too short for the requested frames");
    size_t i = size_t(std::upper_bound(ts.begin(), ts.end(), time) - ts.begin());
    double a = ts[i - 1], b = ts[i];
    return ss[i - 1] + (ss[i] - ss[i - 1]) * (b > a ? (time - a) / (b - a) : 0.0);
  };

  const double height = 1.65 + rng.uniform(-0.05, 0.05);
  const double pitch0 = rng.uniform(-1.5, 0.5) * M_PI / 180;
  Wobble pitch_n(rng, 0.35 * M_PI / 180, 0.4, 2.5), roll_n(rng, 0.25 * M_PI / 180, 0.3, 2.0);
  Wobble yaw_n(rng, 0.15 * M_PI / 180, 0.2, 1.0), height_n(rng, 0.012, 0.8, 3.0);
  Wobble lateral_n(rng, 0.08, 0.05, 0.25);

  Trajectory tr;
  const double dt = 1.0 / fps;
  for (int k = 0; k < frames; ++k) {
    double tk = k * dt;
    double s = s_at(tk);
    // Speed and acceleration from the position history (central differences).
    double s_prev = tk >= dt ? s_at(tk - dt) : s, s_next = s_at(tk + dt);
    double speed = (s_next - s_prev) / (tk >= dt ? 2 * dt : dt);
    double accel = tk >= dt ? (s_next - 2 * s + s_prev) / (dt * dt) : 0.0;
    accel = std::clamp(accel, -4.0, 4.0);
    PathSample p = path.at(s);
    double vib = 0.3 + 0.7 * std::min(1.0, speed / kMaxSpeed);
    double pitch = pitch0 + vib * pitch_n(tk) + 0.004 * accel;
    double roll = vib * roll_n(tk) + 0.003 * speed * speed * p.curvature;
    double yaw = p.heading + yaw_n(tk);

    Eigen::Vector3d f(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
    Eigen::Vector3d r(std::sin(yaw), -std::cos(yaw), 0.0);
    Eigen::Vector3d d = f.cross(r);
    Eigen::Vector3d r2 = std::cos(roll) * r + std::sin(roll) * d;
    Eigen::Vector3d d2 = -std::sin(roll) * r + std::cos(roll) * d;
    Pose pose;
    pose.R.col(0) = r2;
    pose.R.col(1) = d2;
    pose.R.col(2) = f;
    Eigen::Vector2d side(std::sin(p.heading), -std::cos(p.heading));
    // Lateral drift follows distance, not time, so a stopped car does not creep sideways.
    Eigen::Vector2d xy = p.p + lateral_n(0.1 * s) * side;
    pose.t = Eigen::Vector3d(xy.x(), xy.y(), height + vib * height_n(tk));
    tr.poses.push_back(pose);
    tr.times.push_back(tk);
    tr.speeds.push_back(speed);
  }
  return tr;
}

}  // namespace ffvo::synth
