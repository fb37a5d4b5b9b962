// Generating whole KITTI-like sequences. A sequence folder holds
//   image_2/NNNNNN.png  RGB8 frames          depth/NNNNNN.png  uint16 z * 256 (0 = sky / none / > max)
//   sky/NNNNNN.png      uint8, 255 = sky     calib.txt  P0..P3 (the same mono camera), K
//   poses.txt           camera-to-world 3x4 per frame, relative to frame 0, OpenCV camera axes
//   times.txt           seconds              synth.txt  the settings that made it (a manifest)
// It is written into "<out>.partial" and renamed to <out> only when complete, so a folder
// named <out> always holds a whole sequence.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "ffvo/synth/route.h"
#include "ffvo/synth/textures.h"

namespace ffvo::gl { class OffscreenContext; }

namespace ffvo::synth {

struct SequenceOptions {
  std::string out;
  uint64_t seed = 0;
  Split split = Split::kTrain;
  int frames = 200;
  int width = 640, height = 192;
  double fps = 10.0;
  double hfov_deg = 82.0;      // KITTI's colour cameras see about 81.7 degrees across
  bool route_given = false;    // otherwise the seed picks one
  RouteKind route = RouteKind::kCity;
  int supersample = 3;         // odd
  double max_depth = 200.0;    // metres; farther surfaces are written as 0 (invalid)
  bool overwrite = false;      // replace an existing sequence folder (one with synth.txt)
};

// Checks sizes and counts; throws ffvo::Error naming the bad setting.
void validate(const SequenceOptions& o);

// The seed that actually drives a sequence: user seeds of the two splits map to disjoint
// streams, so no test sequence repeats a training one.
uint64_t stream_seed(uint64_t seed, Split split);

// Progress: (frames done, frames total).
using Progress = std::function<void(int, int)>;

struct SequenceStats {
  size_t triangles = 0;
  double path_length_m = 0, seconds_render = 0, seconds_total = 0;
  RouteKind route = RouteKind::kCity;
};

SequenceStats generate_sequence(gl::OffscreenContext& ctx, const SequenceOptions& o,
                                const Progress& progress = nullptr);

// `count` sequences <out>/seq_000 ... with seeds seed, seed+1, ...; routes cycle city, loop,
// straight unless o.route_given. Sequences already complete are kept (so a batch resumes).
void generate_batch(gl::OffscreenContext& ctx, const SequenceOptions& o, int count,
                    const std::function<void(int, int, int, int)>& progress = nullptr);

}  // namespace ffvo::synth
