#include "ffvo/viewer/scene.h"

#include <cmath>
#include <cstdio>

#include "ffvo/runtime/error.h"

namespace ffvo::viewer {

void check_scene(const Scene& s, const std::string& what) {
  size_t poses = 0;
  for (const TrajectoryView& t : s.trajectories) poses += t.count;
  if (s.points.count == 0 && poses == 0)
    throw Error(what + ": nothing to draw (no points and no trajectory poses)");
  if (s.points.count > 0 && !s.points.xyz) throw Error(what + ": points have no positions");
  for (size_t i = 0; i < s.points.count; ++i) {
    const float* p = s.points.xyz + i * 3;
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      char buf[128];
      std::snprintf(buf, sizeof buf, ": point %zu is not finite (%g, %g, %g)", i, p[0], p[1], p[2]);
      throw Error(what + buf);
    }
  }
  for (size_t k = 0; k < s.trajectories.size(); ++k) {
    const TrajectoryView& t = s.trajectories[k];
    const std::string name = t.label.empty() ? "trajectory " + std::to_string(k) : t.label;
    for (size_t i = 0; i < t.count; ++i) {
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(t.positions[i * 3 + a]))
          throw Error(what + ": " + name + " pose " + std::to_string(i) + " is not finite");
      if (t.rotations)
        for (int a = 0; a < 9; ++a)
          if (!std::isfinite(t.rotations[i * 9 + a]))
            throw Error(what + ": " + name + " rotation " + std::to_string(i) + " is not finite");
    }
  }
  if (!(norm(s.up) > 0) || !std::isfinite(norm(s.up)))
    throw Error(what + ": the up direction is zero or not finite");
}

Vec3 up_from_rotations(const TrajectoryView& t, Vec3 fallback) {
  if (!t.rotations || t.count == 0) return fallback;
  Vec3 sum{0, 0, 0};
  for (size_t i = 0; i < t.count; ++i) {
    const double* r = t.rotations + i * 9;  // column 1 of R: the camera's y (down) axis
    sum = sum - Vec3{r[1], r[4], r[7]};
  }
  return norm(sum) > 0 ? normalized(sum) : fallback;
}

}  // namespace ffvo::viewer
