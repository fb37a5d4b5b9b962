#include "ffvo/pipeline/backend.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "ffvo/map/voxel_map.h"
#include "ffvo/pipeline/chunk_record.h"
#include "ffvo/runtime/error.h"

namespace ffvo {

using postopt::ChunkData;
using postopt::ChunkKind;

postopt::LoopRunner stored_loop_runner(const postopt::ChunkStore& store) {
  return [&store](const std::vector<int64_t>& frames) -> std::optional<ChunkData> {
    for (const auto* e : store.entries_of(ChunkKind::kLoop))
      if (e->frames == frames) return store.read(*e, postopt::kChunkAll);
    return std::nullopt;
  };
}

namespace {

// Frame `f` as the network saw it, from the colours of a sequential chunk that holds it.
// Chunks are read once per loop (a loop asks for two windows of consecutive frames).
class StoredFrames {
 public:
  explicit StoredFrames(const postopt::ChunkStore& store) : store_(store) {}
  model::RgbImage frame(int64_t f) {
    for (const auto* e : store_.entries_of(ChunkKind::kSequential)) {
      if (e->frames.empty() || f < e->frames.front() || f > e->frames.back()) continue;
      auto slot = std::lower_bound(e->frames.begin(), e->frames.end(), f);
      if (slot == e->frames.end() || *slot != f) continue;
      auto it = cache_.find(e->id);
      if (it == cache_.end()) {
        if (cache_.size() >= 4) cache_.clear();
        it = cache_.emplace(e->id, store_.read(*e, postopt::kChunkColors)).first;
      }
      const ChunkData& c = it->second;
      if (c.colors.size() != c.n_frames() * c.pixels() * 3)
        throw file_error(store_.dir() + "/" + e->file,
                         "holds no frame colours: loop closure re-runs the network on them (run again, or --no-loops)");
      model::RgbImage img;
      img.width = c.width;
      img.height = c.height;
      const size_t n = c.pixels() * 3, s = size_t(slot - e->frames.begin());
      img.rgb.assign(c.colors.begin() + long(s * n), c.colors.begin() + long((s + 1) * n));
      return img;
    }
    throw Error(store_.dir() + ": no sequential chunk holds frame " + std::to_string(f));
  }

 private:
  const postopt::ChunkStore& store_;
  std::map<int64_t, ChunkData> cache_;
};

double median_depth(const ChunkData& c) {
  std::vector<float> z;
  for (size_t i = 2; i < c.points.size(); i += 3 * 7)
    if (std::isfinite(c.points[i]) && c.points[i] > 0) z.push_back(c.points[i]);
  if (z.empty()) return 1.0;
  std::nth_element(z.begin(), z.begin() + long(z.size() / 2), z.end());
  return z[z.size() / 2];
}

}  // namespace

postopt::LoopRunner network_loop_runner(postopt::ChunkStore& store, model::Model& net, PoseHead head,
                                        bool pose_in_point_units) {
  return [&store, &net, head, pose_in_point_units](const std::vector<int64_t>& frames) -> std::optional<ChunkData> {
    for (const auto* e : store.entries_of(ChunkKind::kLoop))
      if (e->frames == frames) return store.read(*e, postopt::kChunkAll);
    StoredFrames stored(store);
    std::vector<model::RgbImage> imgs;
    for (int64_t f : frames) imgs.push_back(stored.frame(f));
    const int64_t id = int64_t(store.entries_of(ChunkKind::kLoop).size());
    store.put(run_chunk(net, imgs, frames, ChunkKind::kLoop, id, head, pose_in_point_units));
    return store.read(ChunkKind::kLoop, id, postopt::kChunkAll);  // as stored: a resume agrees
  };
}

PipelineResult run_backend(const postopt::ChunkStore& store, const postopt::PostoptOptions& opt,
                           postopt::LoopRunner runner, postopt::PostOptimizer::FinalFrames final_frames,
                           const std::function<void(size_t, size_t)>& aligned) {
  postopt::PostoptOptions o = opt;
  if (!runner) o.loops = false;
  auto seq = store.entries_of(ChunkKind::kSequential);
  if (seq.empty()) throw file_error(store.dir() + "/manifest.json", "lists no sequential chunks");
  for (size_t k = 0; k < seq.size(); ++k)
    if (seq[k]->id != int64_t(k))
      throw file_error(store.dir() + "/manifest.json", "sequential chunk " + std::to_string(k) +
                                                           " is missing (found chunk " + std::to_string(seq[k]->id) +
                                                           "); re-run with --resume to compute it");
  auto loader = [&store](int64_t id) { return store.read(ChunkKind::kSequential, id, postopt::kChunkAll); };
  postopt::PostOptimizer po(o, loader, runner);
  if (final_frames) po.on_final_frames(final_frames);
  for (size_t k = 0; k < seq.size(); ++k) {
    po.add_chunk(store.read(*seq[k], postopt::kChunkAll));
    if (aligned) aligned(k + 1, seq.size());
  }
  PipelineResult r;
  r.details = po.finish();
  r.report = r.details.to_json();
  r.poses = po.frame_poses();
  r.odometry = po.odometry_poses();
  r.chunk_to_world = po.chunk_to_world();
  if (int64_t(r.poses.size()) != store.info().n_frames)
    throw file_error(store.dir() + "/manifest.json", "chunks cover " + std::to_string(r.poses.size()) + " of " +
                                                         std::to_string(store.info().n_frames) + " frames");
  return r;
}

FusedMap fuse_chunks(const postopt::ChunkStore& store, const std::vector<postopt::Sim3>& chunk_to_world, double voxel,
                     const map::FilterOptions& filter, const std::function<void(size_t, size_t)>& progress) {
  auto seq = store.entries_of(ChunkKind::kSequential);
  const size_t n = chunk_to_world.size();
  if (seq.size() < n)
    throw Error(store.dir() + ": " + std::to_string(seq.size()) + " chunks but " + std::to_string(n) +
                " chunk transforms");
  FusedMap res;
  std::unique_ptr<map::VoxelMap> vm;
  for (size_t k = 0; k < n; ++k) {
    ChunkData c = store.read(*seq[k], postopt::kChunkAll);
    if (!vm) {
      res.voxel = voxel > 0 ? voxel : 0.01 * median_depth(c) * chunk_to_world[0].s;
      vm = std::make_unique<map::VoxelMap>(res.voxel, filter);
    }
    // Frame f is fused from the chunk whose centre is nearest, so overlaps are fused once; a
    // frame half-way between two centres goes to the earlier chunk (it was fused twice).
    auto centre = [&](size_t j) { return 0.5 * double(seq[j]->frames.front() + seq[j]->frames.back()); };
    const auto& T = chunk_to_world[k];
    for (size_t f = 0; f < c.n_frames(); ++f) {
      double fi = double(c.frames[f]);
      if (k > 0 && std::abs(fi - centre(k - 1)) <= std::abs(fi - centre(k))) continue;
      if (k + 1 < n && std::abs(fi - centre(k + 1)) < std::abs(fi - centre(k))) continue;
      map::PointMapView v;
      v.width = c.width;
      v.height = c.height;
      v.frame = int32_t(c.frames[f]);
      v.local_points = c.points.data() + f * c.pixels() * 3;
      v.conf_logits = c.conf_logits.data() + f * c.pixels();
      v.rgb = c.colors.empty() ? nullptr : c.colors.data() + f * c.pixels() * 3;
      v.cam_to_world = T.matrix() * c.poses[f].matrix();
      vm->add_frame(v);
      ++res.frames;
    }
    if (progress) progress(k + 1, n);
  }
  if (!vm) return res;
  res.cloud = vm->extract();
  res.voxels = vm->stats().voxels;
  res.memory_mib = double(vm->memory_bytes()) / (1024.0 * 1024.0);
  return res;
}

}  // namespace ffvo
