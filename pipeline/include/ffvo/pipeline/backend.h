// The back half of the pipeline over a chunk store: the Sim(3) post-optimization (sequential
// alignment chain, loop closure, pose graph), the loop runners it re-runs the network through,
// and the fused global cloud. ffvo::Pipeline uses these during and after a drive; `ffvo postopt`
// uses them to re-run the back end alone from a chunk folder.
#pragma once
#include <functional>
#include <vector>

#include "ffvo/map/point_filter.h"
#include "ffvo/pipeline/pipeline.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/postopt/loop_closure.h"
#include "ffvo/postopt/post_optimizer.h"

namespace ffvo {

// Loop chunks already in the store, looked up by the exact frames the back end asks for;
// nullopt for any other frames (`ffvo postopt DIR` closes only the loops the run stored).
postopt::LoopRunner stored_loop_runner(const postopt::ChunkStore& store);

// The stored loop chunk when there is one (a resumed run), else the network re-run on the
// frames as the store kept them (the sequential chunks' colours: bitwise the input the network
// saw), stored as a loop chunk. Needs the store to hold colours.
postopt::LoopRunner network_loop_runner(postopt::ChunkStore& store, model::Model& net, PoseHead head,
                                        bool pose_in_point_units);

// Every sequential chunk of `store` in order (ids 0..n-1, none missing: an error says which),
// then loops through `runner` (empty: no loops) and the pose graph. `final_frames`, when set,
// receives odometry poses as they become final (as PostOptimizer::on_final_frames);
// `aligned(done, total)`, when set, after each sequential chunk.
PipelineResult run_backend(const postopt::ChunkStore& store, const postopt::PostoptOptions& opt,
                           postopt::LoopRunner runner, postopt::PostOptimizer::FinalFrames final_frames = {},
                           const std::function<void(size_t, size_t)>& aligned = {});

// Fuses the first chunk_to_world.size() sequential chunks: every frame once, from the chunk
// whose centre it is nearest, moved into the world by that chunk's Sim(3). voxel <= 0 picks 1/100
// of the median depth of the first chunk. `progress(done, total)` after each chunk, when set.
FusedMap fuse_chunks(const postopt::ChunkStore& store, const std::vector<postopt::Sim3>& chunk_to_world, double voxel,
                     const map::FilterOptions& filter, const std::function<void(size_t, size_t)>& progress = {});

}  // namespace ffvo
