// ffvo render --video: a fly-through of a scene, one offscreen frame per trajectory pose
// (every `stride`-th), the trajectory drawn up to the current pose, written by VideoFileWriter.
#pragma once
#include <string>

#include "ffvo/viewer/render_options.h"
#include "ffvo/viewer/scene.h"

namespace ffvo::cli {

struct VideoSettings {
  std::string path;
  std::string view = "chase";  // chase: behind the current pose; orbit: one turn around the map
  double fps = 30;
  int width = 1280, height = 720;
  int stride = 1;
  double yaw_deg = -60, pitch_deg = 35;  // orbit: the first frame's angles
  bool auto_point_size = true;
};

// Throws ffvo::Error on a scene without a trajectory, a bad setting or an unwritable path;
// nothing is left at settings.path unless the whole video was written.
// Returns false when SIGINT / SIGTERM stopped it (the temporary file is removed then).
bool render_video(const viewer::Scene& scene, viewer::RenderOptions opt, const VideoSettings& settings);

}  // namespace ffvo::cli
