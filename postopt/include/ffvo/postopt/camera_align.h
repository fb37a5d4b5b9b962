// Sim(3) between two chunks from the camera poses of the frames they share, not their point maps.
//
// Why: the network's pose decoder is trained to give one chunk's trajectory in one consistent
// scale, while the point maps of the same frame in two chunks can disagree (a weakly trained
// backbone: docs/ablation.md saw 4-7 % inlier pixels and a systematic 0.85 scale per chunk).
// Aligning on camera centres makes stitching depend only on the trajectory the decoder predicts:
//   R  = chordal mean of R_dst,i R_src,i^T over the shared frames (SVD projection of their sum);
//   s, t = least squares  sum_i |c_dst,i - (s R c_src,i + t)|^2  with R held fixed.
// With R from orientations, collinear centres (straight driving) are not degenerate; only a
// standing camera is (no spread in the source centres), and then the point maps decide
// (align_chunks_auto falls back to align_chunks).
#pragma once
#include "ffvo/postopt/chunk_align.h"

namespace ffvo::postopt {

// Throws ffvo::Error naming the chunks when fewer than 2 frames are shared or the source centres
// do not move (spread below min_spread of the target's median depth).
AlignResult align_on_cameras(const ChunkData& target, const ChunkData& source, const AlignOptions& opt,
                             double min_spread = 1e-3);

// AlignOptions::on decides: points -> align_chunks; cameras -> align_on_cameras, falling back to
// the point maps when the cameras stood still over the overlap.
AlignResult align_chunks_auto(const ChunkData& target, const ChunkData& source, const AlignOptions& opt);

}  // namespace ffvo::postopt
