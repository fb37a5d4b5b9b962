// How the car moves along its path: a speed profile (cruise speeds per street between 0 and
// 15 m/s, slowing for curves, stop-and-go at some intersections and in traffic), then camera
// poses at the frame times with the camera 1.65 m up, looking forward, with small pitch, roll
// and height motion (road vibration, braking dive, cornering roll).
#pragma once
#include <vector>

#include "ffvo/synth/camera.h"
#include "ffvo/synth/route.h"

namespace ffvo::synth {

constexpr double kMaxSpeed = 15.0;  // m/s

struct Trajectory {
  std::vector<Pose> poses;     // camera-to-world, one per frame
  std::vector<double> times;   // seconds, frame k at k / fps
  std::vector<double> speeds;  // m/s
};

// The path length a sequence of `frames` at `fps` may need (it never drives faster).
double required_path_length(int frames, double fps);

// How the car is driven. The defaults are the training drives'; the revisit routes drive
// steadier (no slow streets, no traffic, few stops), so that a lap takes a predictable few
// hundred frames.
struct DriveStyle {
  double slow_share = 0.15;              // streets at 3-6 m/s
  double cruise_lo = 6.0, cruise_hi = kMaxSpeed;
  double stop_at_turn = 0.4, stop_straight = 0.25, traffic = 0.12;
};
DriveStyle route_drive_style(RouteKind kind);

Trajectory make_trajectory(const CarPath& path, const CityLayout& city, int frames, double fps,
                           Rng& rng, const DriveStyle& style = DriveStyle());

}  // namespace ffvo::synth
