// The FFVO decoder's translations and the backbone's points come in different units; this puts
// them in one.
//
// The pose decoder is trained against ground truth normalised so that the mean distance of the
// scene's points from camera 0 is 1 (spec/ffvo.md section 3), with no scale alignment: its
// translations are in that "scene unit". The backbone's local points are trained up to a per-clip
// scale (spec/pi3.md section 6), so their unit is arbitrary. Composing the two as they come
// (world = pose * local) mixes units, and the mix differs per chunk: the same frame's points in two
// chunks then disagree, and so does every chunk alignment built on them (docs/ablation.md,
// session 3). The fix reads the decoder's gauge off its own definition: find beta with
//   mean over confident pixels of |R_i (beta l_ip) + t_i - c_0| = 1,
// i.e. the points in scene units, and divide the translations by beta to bring the poses into the
// points' unit (points stay untouched, so the map and the confidence keep their meaning).
#pragma once
#include <vector>

#include "ffvo/model/model.h"
#include "ffvo/model/rotation.h"

namespace ffvo::model {

// beta above, from `poses` (camera-to-world) and the chunk's local points; pixels whose
// sigmoid(confidence) is at most min_conf are left out (the sky: trained to confidence 0), at most
// ~max_samples pixels are visited. The ground truth's "valid points" are all non-sky pixels, so the
// threshold must drop only what the network is sure is junk: on six training drives of the shipped
// model, mean ATE 6.24 / 5.53 / 5.30 / 5.30 m at 0.1 / 0.03 / 0.01 / 0 (docs/ablation.md), hence
// 0.01 (a higher one keeps only the nearest, most confident pixels and biases beta up). Returns 0 when no pixel qualifies or no positive root exists
// (the cameras moved further than the scene is deep: then there is no scene unit to read).
double ffvo_point_scale(const std::vector<Pose>& poses, const ChunkOutput& out, double min_conf = 0.01,
                        size_t max_samples = 200000);

// The poses with translations divided by beta (beta <= 0: unchanged).
std::vector<Pose> poses_in_point_units(const std::vector<Pose>& poses, double beta);

}  // namespace ffvo::model
