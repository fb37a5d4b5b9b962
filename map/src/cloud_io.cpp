// Open3D's tensor point cloud carries arbitrary per-point attributes, so confidence and frame
// travel in the same binary PLY as the colours. Open3D picks the format from the extension and
// writes to a path it is given, so the temporary name keeps the extension.
#include "ffvo/map/cloud_io.h"

#include <open3d/geometry/PointCloud.h>
#include <open3d/t/geometry/PointCloud.h>
#include <open3d/t/io/PointCloudIO.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "ffvo/runtime/error.h"

namespace ffvo::map {

namespace {

namespace core = open3d::core;

std::string extension_of(const std::string& path) {
  const size_t dot = path.rfind('.');
  const size_t slash = path.rfind('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string checked_extension(const std::string& path) {
  const std::string e = extension_of(path);
  if (e != "ply" && e != "pcd")
    throw file_error(path, "unknown point-cloud format '." + e + "' (use .ply or .pcd)");
  return e;
}

// The vertex count a PLY header declares, or -1 when the header cannot be read; Open3D reports
// an empty PLY only as a failed read, which would hide the real problem.
long ply_vertex_count(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return -1;
  char line[256];
  long n = -1;
  for (int k = 0; k < 64 && std::fgets(line, sizeof line, f); ++k) {
    if (std::sscanf(line, "element vertex %ld", &n) == 1) break;
    if (std::strncmp(line, "end_header", 10) == 0) break;
  }
  std::fclose(f);
  return n;
}

}  // namespace

void write_cloud(const std::string& path, const Cloud& c) {
  const std::string ext = checked_extension(path);
  check_cloud(c, path);
  const int64_t n = int64_t(c.size());
  open3d::t::geometry::PointCloud pc(
      core::Tensor(reinterpret_cast<const float*>(c.positions.data()), {n, 3}, core::Float32));
  if (!c.colors.empty())
    pc.SetPointColors(
        core::Tensor(reinterpret_cast<const uint8_t*>(c.colors.data()), {n, 3}, core::UInt8));
  if (!c.confidence.empty())
    pc.SetPointAttr("confidence", core::Tensor(c.confidence.data(), {n, 1}, core::Float32));
  if (!c.frame.empty())
    pc.SetPointAttr("frame", core::Tensor(c.frame.data(), {n, 1}, core::Int32));
  open3d::io::WritePointCloudOption opt;
  opt.write_ascii = open3d::io::WritePointCloudOption::IsAscii::Binary;
  const std::string tmp = path + ".tmp." + std::to_string(getpid()) + "." + ext;
  if (!open3d::t::io::WritePointCloud(tmp, pc, opt)) {
    std::remove(tmp.c_str());
    throw file_error(path, "Open3D could not write the point cloud");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw file_error(path, "cannot rename the temporary file into place: " + why);
  }
}

Cloud read_cloud(const std::string& path) {
  const std::string ext = checked_extension(path);
  if (access(path.c_str(), R_OK) != 0) throw file_error(path, std::strerror(errno));
  if (ext == "ply" && ply_vertex_count(path) == 0) throw file_error(path, "the cloud has no points");
  open3d::t::geometry::PointCloud pc;
  if (!open3d::t::io::ReadPointCloud(path, pc, {}) || !pc.HasPointPositions())
    throw file_error(path, "Open3D could not read a point cloud from it");
  const core::Tensor pos = pc.GetPointPositions().To(core::Float32).Contiguous();
  const int64_t n = pos.GetLength();
  if (n == 0) throw file_error(path, "the cloud has no points");
  Cloud c;
  c.positions.resize(size_t(n));
  std::memcpy(c.positions.data(), pos.GetDataPtr(), size_t(n) * 3 * sizeof(float));
  if (pc.HasPointColors()) {
    core::Tensor col = pc.GetPointColors();
    // PCD colours come back as floats in [0, 1]; PLY colours as bytes.
    if (col.GetDtype() != core::UInt8)
      col = (col.To(core::Float32) * 255.0f + 0.5f).Clip(0, 255).To(core::UInt8);
    col = col.Contiguous();
    c.colors.resize(size_t(n));
    std::memcpy(c.colors.data(), col.GetDataPtr(), size_t(n) * 3);
  }
  if (pc.HasPointAttr("confidence")) {
    const core::Tensor t = pc.GetPointAttr("confidence").To(core::Float32).Contiguous();
    c.confidence.assign(t.GetDataPtr<float>(), t.GetDataPtr<float>() + n);
  }
  if (pc.HasPointAttr("frame")) {
    const core::Tensor t = pc.GetPointAttr("frame").To(core::Int32).Contiguous();
    c.frame.assign(t.GetDataPtr<int32_t>(), t.GetDataPtr<int32_t>() + n);
  }
  check_cloud(c, path);
  return c;
}

Cloud remove_statistical_outliers(const Cloud& c, int nb_neighbors, double std_ratio) {
  if (nb_neighbors < 1 || !(std_ratio > 0))
    throw Error("statistical outlier removal: need nb_neighbors >= 1 and std_ratio > 0");
  check_cloud(c, "statistical outlier removal");
  open3d::geometry::PointCloud legacy;
  legacy.points_.reserve(c.size());
  for (const Eigen::Vector3f& p : c.positions) legacy.points_.push_back(p.cast<double>());
  const auto result = legacy.RemoveStatisticalOutliers(size_t(nb_neighbors), std_ratio);
  const std::vector<size_t>& kept = std::get<1>(result);
  Cloud out;
  out.reserve(kept.size());
  for (size_t i : kept) {
    out.positions.push_back(c.positions[i]);
    if (!c.colors.empty()) out.colors.push_back(c.colors[i]);
    if (!c.confidence.empty()) out.confidence.push_back(c.confidence[i]);
    if (!c.frame.empty()) out.frame.push_back(c.frame[i]);
  }
  return out;
}

}  // namespace ffvo::map
