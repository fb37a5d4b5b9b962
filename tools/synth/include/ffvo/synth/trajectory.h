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

Trajectory make_trajectory(const CarPath& path, const CityLayout& city, int frames, double fps,
                           Rng& rng);

}  // namespace ffvo::synth
