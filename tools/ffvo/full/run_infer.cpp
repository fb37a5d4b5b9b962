#include "run_infer.h"

#include <chrono>

#include "ffvo/model/pose_gauge.h"
#include "ffvo/postopt/chunk_schedule.h"
#include "ffvo/runtime/error.h"
#include "progress.h"

namespace ffvo::cli {

std::vector<ChunkSpan> plan_chunks(int64_t n, int size, int overlap) {
  std::vector<ChunkSpan> spans;
  for (const auto& r : postopt::chunk_ranges(n, size, overlap))
    spans.push_back({int64_t(spans.size()), r.begin, r.end});
  return spans;
}

LoadedChunk load_chunk(FrameSource& src, const ChunkSpan& span, int input_width,
                       const model::FrameRequirements& req, model::Size2* expected_original) {
  LoadedChunk c;
  for (int64_t i = span.begin; i < span.end; ++i) {
    model::RgbImage img = src.read(i);
    model::Size2 o{img.width, img.height};
    if (expected_original->width == 0) *expected_original = o;
    if (!(o == *expected_original))
      throw Error(src.frame_name(i) + ": frame is " + std::to_string(o.width) + "x" +
                  std::to_string(o.height) + " but the sequence's first frame is " +
                  std::to_string(expected_original->width) + "x" + std::to_string(expected_original->height));
    if (c.resized.empty()) {
      c.original = o;
      c.size = model::size_fixed_width(o.width, o.height, input_width);
      model::check_frame_size(src.frame_name(i), c.size, req);
    }
    model::RgbImage r = (o == c.size) ? img : model::resize_lanczos(img, c.size);
    model::to_chw_float(r, &c.chw);
    c.resized.push_back(std::move(r));
  }
  return c;
}

namespace {
Eigen::Isometry3d to_isometry(const model::Pose& p) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.linear()(r, c) = p[size_t(r * 4 + c)];
    m.translation()(r) = p[size_t(r * 4 + 3)];
  }
  return m;
}
}  // namespace

postopt::ChunkData to_chunk_data(const model::ChunkOutput& out, const ChunkSpan& span,
                                 const LoadedChunk& frames, const InferOptions& opts) {
  postopt::ChunkData d;
  d.kind = postopt::ChunkKind::kSequential;
  d.id = span.id;
  for (int64_t i = span.begin; i < span.end; ++i) d.frames.push_back(i);
  const bool use_pi3 = opts.pose_head == PoseHead::Pi3 || out.poses.empty();
  if ((use_pi3 ? out.pi3_poses : out.poses).size() != d.frames.size())
    throw Error(opts.pose_head == PoseHead::Pi3 ? "the model has no pi3 camera head (--pose-head pi3)"
                                                : "the model produced no poses");
  // pi3's camera head shares the points' unit (it is trained against scale-aligned points); the
  // FFVO decoder's translations are in scene units and are brought into the points' unit here,
  // so that pose * local point is one consistent chunk (model/pose_gauge.h says why).
  std::vector<model::Pose> poses = use_pi3 ? out.pi3_poses : out.poses;
  if (!use_pi3 && opts.ffvo_in_point_units)
    poses = model::poses_in_point_units(poses, model::ffvo_point_scale(poses, out));
  for (const auto& p : poses) d.poses.push_back(to_isometry(p));
  d.height = out.height;
  d.width = out.width;
  d.points = out.local_points;
  d.conf_logits = out.conf;
  if (!out.camera_tokens.empty()) {
    d.feature_dim = out.camera_token_dim;
    d.features = out.camera_tokens;
  } else {
    d.feature_dim = out.pooled_dim;
    d.features = out.pooled_features;
  }
  if (opts.store_colors) {
    for (const auto& r : frames.resized) d.colors.insert(d.colors.end(), r.rgb.begin(), r.rgb.end());
  }
  return d;
}

bool infer_chunks(FrameSource& src, model::Model& net, postopt::ChunkStore& store,
                  const std::vector<ChunkSpan>& spans, const InferOptions& opts, InferStats* stats) {
  auto t0 = std::chrono::steady_clock::now();
  int64_t total = 0;
  for (const auto& s : spans) total += s.end - s.begin;
  Progress progress("inference", total);
  model::Size2 original;
  int64_t done = 0;
  for (const auto& span : spans) {
    if (interrupted()) return false;
    if (store.find(postopt::ChunkKind::kSequential, span.id)) {
      ++stats->chunks_skipped;
      done += span.end - span.begin;
      progress.update(done);
      continue;
    }
    LoadedChunk frames = load_chunk(src, span, opts.input_width, net.requirements(), &original);
    stats->input_size = frames.size;
    model::ChunkOutput out = net.run(frames.chw.data(), int(span.end - span.begin), frames.size.height,
                                     frames.size.width);
    store.put(to_chunk_data(out, span, frames, opts));
    log_debug("chunk %lld: frames %lld..%lld committed", (long long)span.id, (long long)span.begin,
              (long long)span.end - 1);
    ++stats->chunks_run;
    stats->frames_run += span.end - span.begin;
    done += span.end - span.begin;
    progress.update(done);
  }
  progress.finish();
  stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return true;
}

}  // namespace ffvo::cli
