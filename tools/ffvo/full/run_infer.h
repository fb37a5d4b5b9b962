// The inference half of `ffvo run`: frames -> network -> one chunk file per window, written
// through the postopt chunk store so that post-optimization can re-run alone and an interrupted
// run resumes without recomputing committed chunks.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/model/model.h"
#include "ffvo/postopt/chunk_store.h"
#include "frame_source.h"

namespace ffvo::cli {

// Frames [begin, end) of the selected sequence.
struct ChunkSpan {
  int64_t id = 0, begin = 0, end = 0;
};

// The windows of postopt::chunk_ranges, numbered.
std::vector<ChunkSpan> plan_chunks(int64_t n, int size, int overlap);

enum class PoseHead { Ffvo, Pi3 };

struct InferOptions {
  int input_width = 0;            // network input width; 0: the model's own (config) or 518
  PoseHead pose_head = PoseHead::Ffvo;
  // false: the FFVO decoder's translations as trained (scene units, for inspecting the decoder);
  // true: brought into the points' unit so pose * point is consistent (model/pose_gauge.h).
  bool ffvo_in_point_units = true;
  bool store_colors = true;
};

struct InferStats {
  int64_t chunks_run = 0, chunks_skipped = 0, frames_run = 0;
  double seconds = 0;
  model::Size2 input_size;
};

// Loads the frames of one span, pre-processed for the network: (T, 3, H, W) floats and the
// resized 8-bit frames (for map colours). Every frame must have the first frame's size.
struct LoadedChunk {
  model::Size2 original, size;
  std::vector<float> chw;
  std::vector<model::RgbImage> resized;
};
LoadedChunk load_chunk(FrameSource& src, const ChunkSpan& span, int input_width,
                       const model::FrameRequirements& req, model::Size2* expected_original);

// Network output of one span -> the chunk record stored on disk.
postopt::ChunkData to_chunk_data(const model::ChunkOutput& out, const ChunkSpan& span,
                                 const LoadedChunk& frames, const InferOptions& opts);

// Runs every span not yet committed in `store`; stops between chunks when interrupted()
// (the chunks already written stay committed). Returns false when interrupted.
bool infer_chunks(FrameSource& src, model::Model& net, postopt::ChunkStore& store,
                  const std::vector<ChunkSpan>& spans, const InferOptions& opts, InferStats* stats);

}  // namespace ffvo::cli
