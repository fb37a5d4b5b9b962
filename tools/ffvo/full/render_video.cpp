#include "render_video.h"

#include <chrono>
#include <cstdio>
#include <vector>

#include "ffvo/map/lod_octree.h"
#include "ffvo/runtime/error.h"
#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/framing.h"
#include "ffvo/viewer/offscreen.h"
#include "progress.h"
#include "video_writer.h"

namespace ffvo::cli {

bool render_video(const viewer::Scene& scene, viewer::RenderOptions opt, const VideoSettings& v) {
  if (scene.trajectories.empty() || scene.trajectories[0].count == 0)
    throw Error("--video follows a trajectory: give --traj or --gt");
  if (v.view != "chase" && v.view != "orbit")
    throw Error("--video renders the chase or the orbit view, not '" + v.view + "'");
  if (v.stride < 1) throw Error("--stride must be at least 1");
  const size_t poses = scene.trajectories[0].count;
  const size_t n = (poses + size_t(v.stride) - 1) / size_t(v.stride);
  // Open the file first: a path that cannot be written fails before any rendering.
  VideoFileWriter writer(v.path, v.width, v.height, v.fps);
  const viewer::OrbitSpec fitted = viewer::orbit_fit(scene);
  auto camera_at = [&](size_t k) {
    const size_t pose = std::min(poses - 1, k * size_t(v.stride));
    if (v.view == "chase") {
      viewer::ChaseSpec c;
      c.frame = pose;
      return viewer::chase_camera(scene, c, v.width, v.height);
    }
    viewer::OrbitSpec o = fitted;
    o.yaw_deg = v.yaw_deg + 360.0 * double(k) / double(n);
    o.pitch_deg = v.pitch_deg;
    return viewer::orbit_camera(scene, o, v.width, v.height);
  };
  if (v.auto_point_size) {
    // A LOD scene's points are its sample; what is drawn comes from the whole tree.
    const size_t total = scene.lod ? size_t(scene.lod->info().points) : scene.points.count;
    const size_t drawn = opt.point_budget && total > opt.point_budget ? opt.point_budget : total;
    opt.point_size = viewer::auto_point_size(scene, camera_at(n / 2), drawn);
  }
  viewer::OffscreenRenderer renderer(scene, opt, v.width, v.height);
  log_info("video: %s, %s, %dx%d at %g fps, %zu frames (every %d of %zu poses), %s view", v.path.c_str(),
           writer.codec().c_str(), v.width, v.height, v.fps, n, v.stride, poses, v.view.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  install_interrupt_handler();  // ^C stops between frames, leaving nothing half-written
  Progress progress("video", int64_t(n));
  std::vector<viewer::TrajectoryView> cut = scene.trajectories;
  for (size_t k = 0; k < n; ++k) {
    if (interrupted()) {  // the writer's destructor removes the temporary file
      progress.finish();
      log_info("video: interrupted after %zu of %zu frames; %s was not written", k, n, v.path.c_str());
      return false;
    }
    const size_t pose = std::min(poses - 1, k * size_t(v.stride));
    for (size_t t = 0; t < cut.size(); ++t) cut[t].count = std::min(scene.trajectories[t].count, pose + 1);
    writer.write(renderer.render(camera_at(k), opt, cut));
    progress.update(int64_t(k + 1));
  }
  progress.finish();
  writer.finish();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("wrote %s (%zu frames, %dx%d, %g fps, %s, %.1f s, %.2f frames/s)\n", v.path.c_str(), n, v.width,
              v.height, v.fps, writer.codec().c_str(), s, s > 0 ? double(n) / s : 0.0);
  return true;
}

}  // namespace ffvo::cli
