// Cameras the renderer draws through, and the three ways of making one: a top-down
// orthographic view fitted to the content (kilometre-scale maps), a perspective chase view
// behind a chosen frame, and a free orbit around a target.
#pragma once
#include <cstddef>

#include "ffvo/viewer/scene.h"
#include "ffvo/viewer/vec.h"

namespace ffvo::viewer {

struct Camera {
  Mat4 view = identity4();
  Mat4 proj = identity4();
  int width = 0, height = 0;     // image size in pixels
  bool orthographic = false;
  double metres_per_pixel = 0;   // orthographic views only
  Vec3 centre{0, 0, 0};          // orthographic: the world point at the image centre
  double span = 0;               // world length the image height covers at the view's focus
  double near = 0, far = 0;      // clip distances (eye-dome lighting linearizes depth with them)
  Mat4 view_proj() const { return proj * view; }
};

// Top-down: looking along -up, `north` pointing to the top of the image and north x up to the
// right. A world point p lands in pixel column floor(W/2 + dot(p - centre, right) / mpp) and
// row (from the top) floor(H/2 - dot(p - centre, north) / mpp).
struct TopDownSpec {
  Vec3 up{0, 0, 1};
  Vec3 north{0, 0, 0};      // zero: the first trajectory's initial heading, else world +y/x
  Vec3 centre{0, 0, 0};     // used when fit is false
  double metres_per_pixel = 0;
  bool fit = true;          // fit centre and scale to the content
  double margin = 0.04;     // fraction of the image left free on each side when fitting
};
Camera top_down_camera(const Scene& s, const TopDownSpec& spec, int width, int height);

struct ChaseSpec {
  size_t trajectory = 0;    // which trajectory to follow
  size_t frame = 0;
  // Multiples of `unit` (0: scene_unit, ten median pose steps: about 10 m on a 10 Hz drive),
  // so the chase view sits as far behind a 0.005-unit monocular run as behind a metric one.
  double back = 1.4, above = 0.6, ahead = 1.2;
  double unit = 0;
  double fov_y_deg = 55;
};
// Throws ffvo::Error when the trajectory or frame does not exist.
Camera chase_camera(const Scene& s, const ChaseSpec& spec, int width, int height);

struct OrbitSpec {
  Vec3 target{0, 0, 0};
  double yaw_deg = -60, pitch_deg = 35, distance = 50;
  double fov_y_deg = 50;
};
Camera orbit_camera(const Scene& s, const OrbitSpec& spec, int width, int height);
// An orbit framing the content (target at the centre of its percentile bounds, distance from
// their size: stray points far off do not shrink the map to a dot).
OrbitSpec orbit_fit(const Scene& s);

Mat4 look_at(Vec3 eye, Vec3 target, Vec3 up);
Mat4 perspective(double fov_y_deg, double aspect, double z_near, double z_far);
Mat4 orthographic(double left, double right, double bottom, double top, double z_near, double z_far);

// The number of points and trajectory poses inside the camera's view volume, stopping at
// `stop_at` (the empty-view check needs only "any").
size_t count_visible(const Scene& s, const Camera& c, size_t stop_at = 1);

}  // namespace ffvo::viewer
