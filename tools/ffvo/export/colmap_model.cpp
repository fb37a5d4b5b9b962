#include "colmap_model.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <unordered_map>
#include <unordered_set>

#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"

namespace ffvo::exporter {

size_t colmap_param_count(ColmapCameraModel m) { return m == ColmapCameraModel::kSimplePinhole ? 3 : 4; }

const char* colmap_model_name(ColmapCameraModel m) {
  return m == ColmapCameraModel::kSimplePinhole ? "SIMPLE_PINHOLE" : "PINHOLE";
}

void validate(const ColmapModel& m) {
  std::unordered_set<uint32_t> cams;
  for (const auto& c : m.cameras) {
    std::string what = "COLMAP camera " + std::to_string(c.id);
    if (c.id == 0 || !cams.insert(c.id).second) throw Error(what + ": zero or duplicate id");
    if (c.params.size() != colmap_param_count(c.model))
      throw Error(what + ": " + std::to_string(c.params.size()) + " parameters for " + colmap_model_name(c.model));
    if (c.width == 0 || c.height == 0) throw Error(what + ": empty image size");
    for (double p : c.params)
      if (!std::isfinite(p)) throw Error(what + ": non-finite parameter");
  }
  std::unordered_map<uint32_t, size_t> image_points;
  for (const auto& im : m.images) {
    std::string what = "COLMAP image " + std::to_string(im.id) + " (" + im.name + ")";
    if (im.id == 0 || !image_points.emplace(im.id, im.points2d.size()).second)
      throw Error(what + ": zero or duplicate id");
    if (!cams.count(im.camera_id)) throw Error(what + ": camera " + std::to_string(im.camera_id) + " does not exist");
    if (im.name.empty() || im.name.find('\n') != std::string::npos || im.name.find('\0') != std::string::npos)
      throw Error(what + ": empty name or a name with a newline");
    if (!im.q_cw.coeffs().allFinite() || std::abs(im.q_cw.norm() - 1.0) > 1e-6 || !im.t_cw.allFinite())
      throw Error(what + ": pose is not a finite rotation and translation");
  }
  std::unordered_set<uint64_t> pts;
  for (const auto& p : m.points) {
    std::string what = "COLMAP point " + std::to_string(p.id);
    if (p.id == 0 || p.id == kNoPoint3D || !pts.insert(p.id).second) throw Error(what + ": zero or duplicate id");
    if (!p.xyz.allFinite() || !std::isfinite(p.error)) throw Error(what + ": non-finite position or error");
    for (const auto& t : p.track) {
      auto it = image_points.find(t.image_id);
      if (it == image_points.end()) throw Error(what + ": track names missing image " + std::to_string(t.image_id));
      if (t.point2d_idx >= it->second) throw Error(what + ": track names a missing 2-D point");
    }
  }
  for (const auto& im : m.images)
    for (const auto& q : im.points2d)
      if (q.point3d_id != kNoPoint3D && !pts.count(q.point3d_id))
        throw Error("COLMAP image " + std::to_string(im.id) + ": 2-D point names missing 3-D point " +
                    std::to_string(q.point3d_id));
}

namespace {

// Little-endian binary output (every platform this builds on is little-endian; checked once).
class BinWriter {
 public:
  explicit BinWriter(const std::string& path) : f_(path) {
    const uint16_t one = 1;
    uint8_t b;
    std::memcpy(&b, &one, 1);
    if (b != 1) throw Error(path + ": big-endian hosts are not supported by the COLMAP writer");
  }
  template <class T>
  void put(T v) {
    buf_.append(reinterpret_cast<const char*>(&v), sizeof v);
    if (buf_.size() > (1u << 20)) flush();
  }
  void put_string0(const std::string& s) {
    buf_.append(s);
    buf_.push_back('\0');
  }
  void commit() {
    flush();
    f_.commit();
  }

 private:
  void flush() {
    f_.write(buf_);
    buf_.clear();
  }
  AtomicFile f_;
  std::string buf_;
};

std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

void write_colmap_binary(const ColmapModel& m, const std::string& dir) {
  validate(m);
  {
    BinWriter w(dir + "/cameras.bin");
    w.put<uint64_t>(m.cameras.size());
    for (const auto& c : m.cameras) {
      w.put<uint32_t>(c.id);
      w.put<int32_t>(int32_t(c.model));
      w.put<uint64_t>(c.width);
      w.put<uint64_t>(c.height);
      for (double p : c.params) w.put<double>(p);
    }
    w.commit();
  }
  {
    BinWriter w(dir + "/images.bin");
    w.put<uint64_t>(m.images.size());
    for (const auto& im : m.images) {
      w.put<uint32_t>(im.id);
      w.put<double>(im.q_cw.w());
      w.put<double>(im.q_cw.x());
      w.put<double>(im.q_cw.y());
      w.put<double>(im.q_cw.z());
      for (int i = 0; i < 3; ++i) w.put<double>(im.t_cw[i]);
      w.put<uint32_t>(im.camera_id);
      w.put_string0(im.name);
      w.put<uint64_t>(im.points2d.size());
      for (const auto& p : im.points2d) {
        w.put<double>(p.xy.x());
        w.put<double>(p.xy.y());
        w.put<uint64_t>(p.point3d_id);
      }
    }
    w.commit();
  }
  {
    BinWriter w(dir + "/points3D.bin");
    w.put<uint64_t>(m.points.size());
    for (const auto& p : m.points) {
      w.put<uint64_t>(p.id);
      for (int i = 0; i < 3; ++i) w.put<double>(p.xyz[i]);
      for (int i = 0; i < 3; ++i) w.put<uint8_t>(p.rgb[size_t(i)]);
      w.put<double>(p.error);
      w.put<uint64_t>(p.track.size());
      for (const auto& t : p.track) {
        w.put<uint32_t>(t.image_id);
        w.put<uint32_t>(t.point2d_idx);
      }
    }
    w.commit();
  }
}

void write_colmap_text(const ColmapModel& m, const std::string& dir) {
  validate(m);
  std::string s;
  s += "# Camera list with one line of data per camera:\n";
  s += "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  s += "# Number of cameras: " + std::to_string(m.cameras.size()) + "\n";
  for (const auto& c : m.cameras) {
    s += std::to_string(c.id) + " " + colmap_model_name(c.model) + " " + std::to_string(c.width) + " " +
         std::to_string(c.height);
    for (double p : c.params) s += " " + g17(p);
    s += "\n";
  }
  write_file_atomic(dir + "/cameras.txt", s);

  s.clear();
  size_t n_obs = 0;
  for (const auto& im : m.images) n_obs += im.points2d.size();
  s += "# Image list with two lines of data per image:\n";
  s += "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n";
  s += "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  s += "# Number of images: " + std::to_string(m.images.size()) + ", mean observations per image: " +
       g17(m.images.empty() ? 0.0 : double(n_obs) / double(m.images.size())) + "\n";
  AtomicFile images(dir + "/images.txt");
  for (const auto& im : m.images) {
    s += std::to_string(im.id) + " " + g17(im.q_cw.w()) + " " + g17(im.q_cw.x()) + " " + g17(im.q_cw.y()) + " " +
         g17(im.q_cw.z()) + " " + g17(im.t_cw.x()) + " " + g17(im.t_cw.y()) + " " + g17(im.t_cw.z()) + " " +
         std::to_string(im.camera_id) + " " + im.name + "\n";
    for (size_t i = 0; i < im.points2d.size(); ++i) {
      const auto& p = im.points2d[i];
      if (i) s += " ";
      s += g17(p.xy.x()) + " " + g17(p.xy.y()) + " " +
           (p.point3d_id == kNoPoint3D ? std::string("-1") : std::to_string(p.point3d_id));
    }
    s += "\n";
    if (s.size() > (1u << 20)) {
      images.write(s);
      s.clear();
    }
  }
  images.write(s);
  images.commit();

  s.clear();
  double track_sum = 0;
  for (const auto& p : m.points) track_sum += double(p.track.size());
  s += "# 3D point list with one line of data per point:\n";
  s += "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  s += "# Number of points: " + std::to_string(m.points.size()) + ", mean track length: " +
       g17(m.points.empty() ? 0.0 : track_sum / double(m.points.size())) + "\n";
  AtomicFile points(dir + "/points3D.txt");
  for (const auto& p : m.points) {
    s += std::to_string(p.id) + " " + g17(p.xyz.x()) + " " + g17(p.xyz.y()) + " " + g17(p.xyz.z()) + " " +
         std::to_string(p.rgb[0]) + " " + std::to_string(p.rgb[1]) + " " + std::to_string(p.rgb[2]) + " " +
         g17(p.error);
    for (const auto& t : p.track) s += " " + std::to_string(t.image_id) + " " + std::to_string(t.point2d_idx);
    s += "\n";
    if (s.size() > (1u << 20)) {
      points.write(s);
      s.clear();
    }
  }
  points.write(s);
  points.commit();
}

}  // namespace ffvo::exporter
