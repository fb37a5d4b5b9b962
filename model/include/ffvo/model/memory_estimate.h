// Peak memory of running the network on one chunk, from the config alone (no weights loaded),
// so a scheduler can declare a task's memory before it starts the process (tools/fleet,
// `ffvo inspect --estimate`). The terms are the ones docs/perf_model.md 2 measured: the mapped
// weights (every page is touched by one pass), the Arena that Model::run reserves for the
// chunk shape, and the chunk's input tensor and outputs, all linear in the chunk's frames.
// Not counted: when frames run one per thread (docs/model.md, "Threads"), each thread's frame
// scratch lives in an arena of its own (measured: +53 MiB for the full-size network on 2 threads,
// < 1 MiB for the shipped small one); the estimate's 16 MiB margin covers the small network only.
#pragma once
#include <cstdint>

#include "ffvo/model/config.h"
#include "ffvo/model/preprocess.h"

namespace ffvo::model {

struct ChunkMemoryEstimate {
  uint64_t weights_bytes = 0;    // the blob file, mapped
  uint64_t arena_bytes = 0;      // Model::run's scratch block for this chunk shape
  uint64_t chunk_io_bytes = 0;   // float input (T,3,H,W) + ChunkOutput (points, conf, descriptors)
  uint64_t peak_bytes() const { return weights_bytes + arena_bytes + chunk_io_bytes; }
};

// The Arena block Model::run reserves for `frames` frames of network input `input` (the same
// plan; tests/model/test_memory_estimate.cpp checks it against a real run). row_chunk is
// ExecContext::row_chunk. Throws ffvo::Error for frames < 1 or an input off the patch grid.
uint64_t plan_chunk_arena_bytes(const ModelConfig& cfg, int frames, Size2 input,
                                int64_t row_chunk = 2048);

// All three terms for one chunk; weight_bytes is the blob's file size.
ChunkMemoryEstimate estimate_chunk_memory(const ModelConfig& cfg, uint64_t weight_bytes, int frames,
                                          Size2 input);

}  // namespace ffvo::model
