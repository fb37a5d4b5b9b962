// Input and output files of `ffvo bench` for comparisons with other runtimes (bench/peers):
// the frames come from a safetensors file (tensor "frames", (T, 3, H, W) RGB in [0,1], as
// tools/reference/safetensors_io.py writes it) so every runtime sees the same input, and the
// network outputs go to a safetensors file the Python side reads with the same module.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/model/model.h"
#include "ffvo/quant/safetensors.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

namespace ffvo::cli {

struct BenchFrames {
  std::vector<float> chw;
  int t = 0, height = 0, width = 0;
};

inline BenchFrames read_bench_frames(const std::string& path) {
  quant::SafetensorsFile f(path);
  const quant::SafetensorsTensor& x = f.get("frames");
  if (x.shape.size() != 4 || x.shape[1] != 3 || x.shape[0] < 1 || x.shape[2] < 1 || x.shape[3] < 1)
    throw file_error(path, "tensor 'frames': expected shape (T, 3, H, W), got " + x.shape_string());
  BenchFrames b;
  b.t = int(x.shape[0]), b.height = int(x.shape[2]), b.width = int(x.shape[3]);
  b.chw = f.read_f32(x.name);
  for (float v : b.chw)
    if (!(v >= 0.0f && v <= 1.0f))
      throw file_error(path, "tensor 'frames': values must be finite and in [0, 1]");
  return b;
}

// F32 tensors of one chunk's outputs: local_points (T,H,W,3), conf (T,H,W), poses (T,4,4)
// and pi3_poses (T,4,4) where the blob has the branches.
inline void write_bench_outputs(const std::string& path, const model::ChunkOutput& out) {
  struct Item {
    std::string name;
    std::vector<int64_t> shape;
    std::vector<float> data;
  };
  const int64_t t = out.frames, h = out.height, w = out.width;
  std::vector<Item> items;
  items.push_back({"local_points", {t, h, w, 3}, out.local_points});
  items.push_back({"conf", {t, h, w}, out.conf});
  auto poses = [](const std::vector<model::Pose>& p) {
    std::vector<float> v;
    for (const model::Pose& m : p) v.insert(v.end(), m.begin(), m.end());
    return v;
  };
  if (!out.poses.empty()) items.push_back({"poses", {t, 4, 4}, poses(out.poses)});
  if (!out.pi3_poses.empty()) items.push_back({"pi3_poses", {t, 4, 4}, poses(out.pi3_poses)});
  Json header = Json::object();
  uint64_t offset = 0;
  for (const Item& it : items) {
    Json e = Json::object();
    e["dtype"] = "F32";
    Json shape = Json::array();
    for (int64_t d : it.shape) shape.push_back(d);
    e["shape"] = shape;
    const uint64_t n = uint64_t(it.data.size()) * sizeof(float);
    Json range = Json::array();
    range.push_back(offset);
    range.push_back(offset + n);
    e["data_offsets"] = range;
    header[it.name] = e;
    offset += n;
  }
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');  // data starts 8-byte aligned
  const uint64_t len = text.size();
  unsigned char len_le[8];
  for (int i = 0; i < 8; ++i) len_le[i] = static_cast<unsigned char>(len >> (8 * i));
  AtomicFile f(path);
  f.write(len_le, 8);
  f.write(text);
  for (const Item& it : items) f.write(it.data.data(), it.data.size() * sizeof(float));
  f.commit();
}

}  // namespace ffvo::cli
