// The network's output for a set of frames -> the chunk record the store keeps on disk and the
// back end aligns (postopt/chunk_store.h): poses of the chosen head in the chunk's gauge, local
// point maps, confidences, per-frame descriptors for loop detection and the frames' colours.
#pragma once
#include <cstdint>
#include <vector>

#include "ffvo/model/image_io.h"
#include "ffvo/model/model.h"
#include "ffvo/pipeline/pipeline.h"
#include "ffvo/postopt/chunk_store.h"

namespace ffvo {

// Runs the network on `frames` (all of the network's input size) and returns the chunk record
// for global frame numbers `ids` (one per frame). `kind` / `id` label it. Throws ffvo::Error
// when the model lacks the chosen pose head.
postopt::ChunkData run_chunk(model::Model& net, const std::vector<model::RgbImage>& frames,
                             const std::vector<int64_t>& ids, postopt::ChunkKind kind, int64_t id,
                             PoseHead head, bool pose_in_point_units, double* network_s = nullptr);

}  // namespace ffvo
