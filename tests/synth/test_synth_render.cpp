// Rendering geometry checks: metric depth from the float z attachment, the pixel-centre and
// principal-point conventions of the projection, and sky where nothing is drawn.
#include <gtest/gtest.h>

#include <cmath>

#include "ffvo/synth/camera.h"
#include "ffvo/synth/scene_renderer.h"
#include "ffvo/synth/textures.h"
#include "ffvo/synth/world_mesh.h"
#include "synth_test_context.h"

using namespace ffvo::synth;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Camera at height h looking along world +x (OpenCV axes: x right = world -y, y down = -z).
Pose forward_pose(double h) {
  Pose p;
  p.R.col(0) = Vector3d(0, -1, 0);
  p.R.col(1) = Vector3d(0, 0, -1);
  p.R.col(2) = Vector3d(1, 0, 0);
  p.t = Vector3d(0, 0, h);
  return p;
}

void quad(WorldMesh* m, Vector3d a, Vector3d b, Vector3d c, Vector3d d) {
  const Vector3d p[4] = {a, b, c, d};
  const Vector2d uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const Rgba t[4];
  m->warped_quad(kAsphalt, p, uv, t, 1000.0);
}

FrameImage render(const WorldMesh& world, const TextureSet& tex, const Intrinsics& k, int ss, const Pose& pose) {
  auto& ctx = synth_test_context();
  SceneRenderer r(ctx.gl(), k, ss, world, tex, Atmosphere());
  FrameImage f;
  r.render(pose, &f);
  return f;
}

}  // namespace

TEST(SynthRender, PlaneAtKnownDistanceHasExactDepth) {
  const TextureSet tex = make_textures(1, Split::kTrain);
  WorldMesh world(Warp{}, tex);
  const double D = 7.3;  // a wall facing the camera, far larger than the view
  quad(&world, {D, 50, -50}, {D, -50, -50}, {D, -50, 50}, {D, 50, 50});
  const Intrinsics k = intrinsics_from_hfov(96, 40, 82);
  for (int ss : {1, 3}) {
    FrameImage f = render(world, tex, k, ss, forward_pose(1.65));
    ASSERT_EQ(f.width, 96);
    for (float z : f.z) ASSERT_NEAR(z, D, 1.0 / 256) << "supersample " << ss;
  }
}

TEST(SynthRender, GroundPlaneDepthMatchesRayIntersection) {
  // Every pixel below the horizon sees the plane z = 0; its depth follows from the pixel's ray
  // through the calibrated pinhole. This checks fx, fy, cx, cy and the pixel-centre convention.
  const TextureSet tex = make_textures(2, Split::kTrain);
  WorldMesh world(Warp{}, tex);
  quad(&world, {-500, -500, 0}, {500, -500, 0}, {500, 500, 0}, {-500, 500, 0});
  const Intrinsics k = intrinsics_from_hfov(120, 48, 82);
  const double h = 1.65;
  const Pose pose = forward_pose(h);
  for (int ss : {1, 3}) {
    FrameImage f = render(world, tex, k, ss, pose);
    int checked = 0;
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        Vector3d ray_cam((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        Vector3d ray_w = pose.R * ray_cam;
        float z = f.z[size_t(v) * k.width + u];
        if (ray_w.z() > -0.02) continue;  // at or above the horizon (or too grazing)
        double expected = -h / ray_w.z();   // ray_cam.z = 1, so the ray parameter is the depth
        if (expected > 400) continue;
        ASSERT_NEAR(z, expected, std::max(1.0 / 256, 1e-4 * expected)) << "pixel " << u << "," << v;
        ++checked;
      }
    EXPECT_GT(checked, k.width * k.height / 3);
  }
}

TEST(SynthRender, KnownPointProjectsOntoRenderedPixel) {
  const TextureSet tex = make_textures(3, Split::kTrain);
  const Intrinsics k = intrinsics_from_hfov(160, 64, 82);
  const Pose pose = forward_pose(1.5);
  // Off-centre points, so a wrong principal point or half-pixel shift would miss.
  for (Vector3d p : {Vector3d(12.0, 3.1, 2.2), Vector3d(9.0, -4.0, 0.6), Vector3d(20.0, 0.7, 1.9)}) {
    WorldMesh world(Warp{}, tex);
    // A square facing the camera, 1.2 pixels across: it covers the pixel centre nearest to the
    // projected point (at most 0.5 px away per axis) only if the projection is right to 0.1 px.
    const double s = 0.6 * pose.to_camera(p).z() / k.fx;
    quad(&world, {p.x(), p.y() + s, p.z() - s}, {p.x(), p.y() - s, p.z() - s}, {p.x(), p.y() - s, p.z() + s},
         {p.x(), p.y() + s, p.z() + s});
    FrameImage f = render(world, tex, k, 1, pose);
    Vector3d pc = pose.to_camera(p);
    Vector2d uv = k.project(pc);
    int u = int(std::lround(uv.x())), v = int(std::lround(uv.y()));
    ASSERT_TRUE(u >= 0 && u < k.width && v >= 0 && v < k.height);
    EXPECT_NEAR(f.z[size_t(v) * k.width + u], pc.z(), 1.0 / 256) << "point " << p.transpose();
    int covered = 0;
    for (float z : f.z) covered += z > 0;
    EXPECT_LE(covered, 4) << "a 1.2-pixel square covers at most 2 x 2 pixel centres";
  }
}

TEST(SynthRender, NothingDrawnIsSky) {
  const TextureSet tex = make_textures(4, Split::kTrain);
  WorldMesh world(Warp{}, tex);
  quad(&world, {-500, -500, 0}, {500, -500, 0}, {500, 500, 0}, {-500, 500, 0});
  const Intrinsics k = intrinsics_from_hfov(64, 32, 82);
  Pose up = forward_pose(1.65);  // pitch the camera 60 degrees up: only sky in view
  const double a = 60 * M_PI / 180;
  up.R.col(2) = Vector3d(std::cos(a), 0, std::sin(a));
  up.R.col(1) = Vector3d(std::sin(a), 0, -std::cos(a));
  FrameImage f = render(world, tex, k, 3, up);
  for (float z : f.z) ASSERT_EQ(z, 0.0f);
  // The sky pass colours every pixel (no black holes).
  for (size_t i = 0; i < f.rgb.size(); i += 3) ASSERT_GT(int(f.rgb[i]) + f.rgb[i + 1] + f.rgb[i + 2], 150);
}
