// Simulated network outputs along a real (KITTI ground-truth) trajectory, to validate the back end
// without the network. Noise model (docs/long_horizon.md "Simulation"):
//   world     ground (1.65 m below the path, height interpolated from the path) plus "buildings":
//             vertical cylinders hashed on a 12 m grid, kept off the road (>= 4 m from the path);
//   gauge     each chunk in its own random Sim(3): log-scale ~ N(log 0.1, 1), random rotation,
//             translation ~ N(0, 20^2) per axis (chunk units);
//   poses     relative to the chunk's first frame: per-frame rotation noise, a per-chunk yaw-rate
//             bias (integrated: rotation drift), translation noise proportional to distance, and a
//             per-chunk linear scale ramp across the chunk (scale drift - what overlap alignment
//             cannot remove and loop closure must);
//   points    ray-cast local point maps (W x H pixels), scaled with their frame's ramp, relative
//             depth noise, a share of gross outliers with low confidence, sky at low confidence;
//   features  random Fourier features of (x, z) and heading + noise: the same place seen in the same
//             direction gives cosine ~0.9+, other places ~0;
//   loops     the re-run on frames from both ends: if the ends are truly co-visible the loop chunk
//             is simulated like any chunk; otherwise the "network" is fooled - it places the second
//             window as if it were at the first (its own geometry, the wrong place).
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/trajectory_io.h"

namespace ffvo::postopt {

struct SimNoise {
  int width = 32, height = 10;
  double hfov_deg = 81;
  int feature_dim = 64;
  double rot_noise_deg = 0.05;      // per frame
  double yaw_rate_deg = 0.01;       // std of the per-chunk yaw bias, deg per frame
  double trans_noise_rel = 0.002;   // of the distance from the chunk's first frame
  double trans_noise_abs = 0.02;    // m
  double scale_ramp = 0.02;         // std of the per-chunk scale change across the chunk
  double point_noise_rel = 0.02;
  double outlier_fraction = 0.03;
  double feature_noise = 0.05;
  double covisible_dist = 12;       // m, for the loop re-run
  double covisible_angle_deg = 40;
  // Noise the back end does not assume (issue 16 §1; all off by default). Unlike the per-chunk
  // terms above, these are shared by the chunks that overlap, so alignment cannot remove them:
  double log_scale_walk = 0;        // std per frame of a random walk of log-scale along the drive
  double rot_drift_deg = 0;         // std per frame of a correlated (AR(1), 0.98) angular rate, deg
  int64_t bad_scale_chunk = -1;     // this chunk's point maps 2x too far (its poses not)
};

// The chunk without the frames in `drop` (what a chunk whose overlap lost half its frames looks
// like to the back end).
ChunkData without_frames(const ChunkData& c, const std::vector<int64_t>& drop);

class KittiChunkSimulator {
 public:
  KittiChunkSimulator(const Trajectory& gt, const SimNoise& noise, uint64_t seed);
  ~KittiChunkSimulator();
  KittiChunkSimulator(const KittiChunkSimulator&) = delete;
  KittiChunkSimulator& operator=(const KittiChunkSimulator&) = delete;

  // Deterministic in (seed, kind, id, frames).
  ChunkData sequential_chunk(int64_t id, int64_t begin, int64_t end) const;
  ChunkData loop_chunk(int64_t id, const std::vector<int64_t>& frames) const;
  bool covisible(int64_t a, int64_t b) const;
  size_t n_frames() const;

 struct World;  // the procedural world and noise state (kitti_sim.cpp)

 private:
  World* w_;
};

}  // namespace ffvo::postopt
