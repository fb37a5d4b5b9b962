// A COLMAP sparse model (cameras, images, 3-D points) and its writers, in COLMAP's own binary
// (cameras.bin, images.bin, points3D.bin) and text (*.txt) formats as COLMAP 3.x reads them
// (https://colmap.github.io/format.html). Only the standard library and Eigen: the writer
// knows nothing of runs, chunks, Open3D or GL.
//
// Conventions are COLMAP's: an image's pose is world-to-camera (R_cw as qw qx qy qz, t_cw),
// pixel coordinates put the centre of the top-left pixel at (0.5, 0.5), ids start at 1 and a
// 2-D point with no 3-D point has point3D_id = kNoPoint3D.
#pragma once
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ffvo::exporter {

enum class ColmapCameraModel : int32_t { kSimplePinhole = 0, kPinhole = 1 };

struct ColmapCamera {
  uint32_t id = 1;
  ColmapCameraModel model = ColmapCameraModel::kPinhole;
  uint64_t width = 0, height = 0;
  std::vector<double> params;  // SIMPLE_PINHOLE: f cx cy; PINHOLE: fx fy cx cy
};

struct ColmapPoint2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  uint64_t point3d_id = 0;
};

struct ColmapImage {
  uint32_t id = 1;
  Eigen::Quaterniond q_cw = Eigen::Quaterniond::Identity();  // world -> camera rotation
  Eigen::Vector3d t_cw = Eigen::Vector3d::Zero();
  uint32_t camera_id = 1;
  std::string name;  // relative to the image folder
  std::vector<ColmapPoint2D> points2d;
};

struct ColmapTrackElement {
  uint32_t image_id = 0, point2d_idx = 0;
};

struct ColmapPoint3D {
  uint64_t id = 1;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> rgb{{0, 0, 0}};
  double error = 0;  // mean reprojection error in pixels
  std::vector<ColmapTrackElement> track;
};

constexpr uint64_t kNoPoint3D = ~uint64_t(0);

struct ColmapModel {
  std::vector<ColmapCamera> cameras;
  std::vector<ColmapImage> images;
  std::vector<ColmapPoint3D> points;
};

// Number of parameters of a camera model (3 or 4).
size_t colmap_param_count(ColmapCameraModel m);
const char* colmap_model_name(ColmapCameraModel m);  // "SIMPLE_PINHOLE" | "PINHOLE"

// Throws ffvo::Error naming the first inconsistency: duplicate or zero ids, an image naming a
// missing camera, a track naming a missing image or 2-D point, a 2-D point naming a missing
// 3-D point, a wrong parameter count, non-finite values, a non-unit quaternion.
void validate(const ColmapModel& m);

// Writes the three files into `dir` (which must exist), each through ffvo::AtomicFile.
void write_colmap_binary(const ColmapModel& m, const std::string& dir);
void write_colmap_text(const ColmapModel& m, const std::string& dir);

}  // namespace ffvo::exporter
