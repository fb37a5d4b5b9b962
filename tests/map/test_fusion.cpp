// Fusion of ray-cast depth maps from known poses must reconstruct the known planes and boxes
// to within a voxel, and its memory must follow the mapped volume, not the frame count.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ffvo/map/frame_export.h"
#include "ffvo/map/synthetic_scene.h"
#include "ffvo/map/voxel_map.h"
#include "ffvo/runtime/error.h"

using namespace ffvo::map;

namespace {

// World: z up, ground plane z = 0, a box on it, a wall at y = 6.
Scene known_scene() {
  Scene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0, {{90, 90, 90}}});
  s.planes.push_back({Eigen::Vector3d(0, 1, 0), 6.0, {{40, 120, 40}}});
  s.boxes.push_back({Eigen::Vector3d(8, -1.5, 0), Eigen::Vector3d(10, 1.5, 2), {{200, 50, 30}}});
  s.max_range = 30;
  return s;
}

// Camera at (x, 0, 1.5) looking along +x (yawed by `yaw`): OpenCV axes x right = -y_world,
// y down = -z_world, z forward = +x_world.
Eigen::Matrix4d camera_pose(double x, double yaw) {
  Eigen::Matrix3d base;
  base.col(0) = Eigen::Vector3d(0, -1, 0);
  base.col(1) = Eigen::Vector3d(0, 0, -1);
  base.col(2) = Eigen::Vector3d(1, 0, 0);
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * base;
  p.topRightCorner<3, 1>() = Eigen::Vector3d(x, 0, 1.5);
  return p;
}

double box_distance(const SceneBox& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d out = (b.min - p).cwiseMax(p - b.max).cwiseMax(0.0);
  if (out.norm() > 0) return out.norm();
  const Eigen::Vector3d in = (p - b.min).cwiseMin(b.max - p);
  return in.minCoeff();
}

double scene_distance(const Scene& s, const Eigen::Vector3d& p) {
  double d = 1e30;
  for (const ScenePlane& pl : s.planes) d = std::min(d, std::abs(pl.normal.dot(p) - pl.offset));
  for (const SceneBox& b : s.boxes) d = std::min(d, box_distance(b, p));
  return d;
}

const Pinhole kCam{160, 120, 110, 110, 80, 60};

}  // namespace

TEST(Fusion, ReconstructsPlanesAndBoxWithinAVoxel) {
  const Scene scene = known_scene();
  const double voxel = 0.05;
  VoxelMap map(voxel);
  for (int f = 0; f < 6; ++f) {
    const PointMap m = render_point_map(scene, kCam, camera_pose(0.5 * f, 0.1 * (f % 3) - 0.1), f);
    map.add_frame(m.view());
  }
  const Cloud c = map.extract();
  ASSERT_GT(c.size(), 5000u);
  EXPECT_EQ(map.stats().frames, 6u);
  EXPECT_EQ(map.stats().voxels, c.size());
  size_t on_box = 0, on_ground = 0, on_wall = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d p = c.positions[i].cast<double>();
    ASSERT_LE(scene_distance(scene, p), voxel) << "point " << i << " at " << p.transpose();
    if (box_distance(scene.boxes[0], p) <= voxel) ++on_box;
    if (std::abs(p.z()) <= voxel) ++on_ground;
    if (std::abs(p.y() - 6.0) <= voxel) ++on_wall;
    // Colours are the surfaces' own (means of identical colours).
    if (box_distance(scene.boxes[0], p) < 0.01 && std::abs(p.z()) > 0.1) {
      EXPECT_EQ(c.colors[i], (std::array<uint8_t, 3>{{200, 50, 30}}));
    }
  }
  EXPECT_GT(on_box, 300u);
  EXPECT_GT(on_ground, 1000u);
  EXPECT_GT(on_wall, 100u);
  // Coverage: the box's front face (x = 8, seen head on) is filled at voxel spacing.
  for (double y = -1.3; y <= 1.3; y += 0.2) {
    for (double z = 0.2; z <= 1.8; z += 0.2) {
      const Eigen::Vector3f q(8.0f, float(y), float(z));
      float best = 1e9f;
      for (const Eigen::Vector3f& p : c.positions) best = std::min(best, (p - q).norm());
      EXPECT_LE(best, voxel) << "front face hole at y=" << y << " z=" << z;
    }
  }
}

TEST(Fusion, MemoryFollowsVolumeNotFrames) {
  const Scene scene = known_scene();
  VoxelMap map(0.1);
  const PointMap m = render_point_map(scene, kCam, camera_pose(0, 0), 0);
  map.add_frame(m.view());
  const size_t voxels = map.stats().voxels;
  const size_t bytes = map.memory_bytes();
  for (int k = 0; k < 20; ++k) map.add_chunk({m.view()});
  EXPECT_EQ(map.stats().voxels, voxels);
  EXPECT_EQ(map.memory_bytes(), bytes);
  EXPECT_EQ(map.stats().frames, 21u);
  // Re-fusing identical points leaves the means where they were.
  const Cloud once = [&] {
    VoxelMap one(0.1);
    one.add_frame(m.view());
    return one.extract();
  }();
  const Cloud many = map.extract();
  ASSERT_EQ(once.size(), many.size());
  for (size_t i = 0; i < once.size(); ++i)
    ASSERT_LT((once.positions[i] - many.positions[i]).norm(), 1e-5f);
  // Every voxel was seen at least once per frame, so 21 times.
  EXPECT_EQ(map.extract(21).size(), voxels);
}

TEST(Fusion, RunningMeansOfPositionColourAndConfidence) {
  VoxelMap map(1.0);
  const uint8_t a[3] = {0, 100, 200}, b[3] = {100, 200, 0};
  map.add_point(Eigen::Vector3f(0.2f, 0.2f, 0.2f), a, 0.2f, 7);
  map.add_point(Eigen::Vector3f(0.6f, 0.4f, 0.8f), b, 0.6f, 9);
  map.add_point(Eigen::Vector3f(-0.5f, 0.5f, 0.5f), a, 1.0f, 9);  // another voxel
  const Cloud c = map.extract();
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(c.positions[0].x(), 0.4f, 1e-6f);
  EXPECT_NEAR(c.positions[0].y(), 0.3f, 1e-6f);
  EXPECT_NEAR(c.positions[0].z(), 0.5f, 1e-6f);
  EXPECT_EQ(c.colors[0], (std::array<uint8_t, 3>{{50, 150, 100}}));
  EXPECT_NEAR(c.confidence[0], 0.4f, 1e-6f);
  EXPECT_EQ(c.frame[0], 7);
  EXPECT_EQ(c.frame[1], 9);
  // min_count drops the voxel seen once.
  EXPECT_EQ(map.extract(2).size(), 1u);
}

TEST(Fusion, FrameExportIsTheFilteredWorldPointMap) {
  const Scene scene = known_scene();
  const PointMap m = render_point_map(scene, kCam, camera_pose(1.0, 0.05), 3);
  const Cloud c = frame_world_cloud(m.view());
  ASSERT_GT(c.size(), 1000u);
  for (size_t i = 0; i < c.size(); ++i) {
    ASSERT_LT(scene_distance(scene, c.positions[i].cast<double>()), 1e-3);
    ASSERT_EQ(c.frame[i], 3);
  }
}

TEST(Fusion, BadInputIsAClearError) {
  EXPECT_THROW(VoxelMap(0.0), ffvo::Error);
  EXPECT_THROW(VoxelMap(-1.0), ffvo::Error);
  VoxelMap map(0.1);
  PointMap m = render_point_map(known_scene(), kCam, camera_pose(0, 0), 4);
  m.cam_to_world(0, 0) = std::nan("");
  try {
    map.add_frame(m.view());
    FAIL() << "non-finite pose accepted";
  } catch (const ffvo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4"), std::string::npos) << e.what();
  }
  const uint8_t c[3] = {0, 0, 0};
  EXPECT_THROW(map.add_point(Eigen::Vector3f(1e6f, 0, 0), c, 1, 0), ffvo::Error);
  PointMapView empty;
  EXPECT_THROW(map.add_frame(empty), ffvo::Error);
}

TEST(StreetWorld, FramesSeeTheRoadAndTheFacadesOfOneStaticStreet) {
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i <= 100; ++i) path.emplace_back(i * 1.0, 0.0, 1.5);  // camera_pose's height
  const StreetWorld world(path, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(world.panel_count(), 20u);  // 10 panels of 10 m a side
  const Pinhole cam{96, 48, 60, 60, 48, 24};
  size_t road = 0, wall = 0;
  for (int f : {10, 40}) {
    const PointMap m = world.render(cam, camera_pose(f, 0.0), f);
    const Cloud c = frame_world_cloud(m.view());
    ASSERT_GT(c.size(), 1000u);
    for (const Eigen::Vector3f& p : c.positions) {
      // The road is 1.65 m below the camera; facades stand on it, 12 m high, 9 m to the sides.
      const bool on_road = std::abs(p.z() + 0.15f) < 1e-3;
      const bool on_wall = std::abs(std::abs(p.y()) - 9.0f) < 1e-3 && p.z() >= -0.151f && p.z() <= 11.851f;
      ASSERT_TRUE(on_road || on_wall) << p.transpose();
      road += on_road;
      wall += on_wall;
    }
  }
  EXPECT_GT(road, 1000u);
  EXPECT_GT(wall, 1000u);
}
