// The top of a LOD tree as an ordinary point array: each node is an even sample of its cube,
// so whole levels are an even sample of the cloud, good for percentiles and framing.
#include <string>
#include <vector>

#include "ffvo/runtime/error.h"

#include "ffvo/viewer/lod_view.h"

namespace ffvo::viewer {

PointsView LodSample::view() const {
  PointsView v;
  v.count = xyz.size() / 3;
  v.xyz = xyz.data();
  v.rgb = rgb.empty() ? nullptr : rgb.data();
  v.confidence = confidence.empty() ? nullptr : confidence.data();
  return v;
}

LodSample lod_sample(const map::LodOctree& lod, size_t max_points) {
  const map::LodInfo& info = lod.info();
  const std::vector<map::LodNode>& nodes = lod.nodes();
  LodSample s;
  std::vector<uint32_t> level;
  if (!nodes.empty()) level.push_back(0);
  std::vector<map::LodPoint> buf;
  size_t taken = 0;
  while (!level.empty()) {
    size_t points = 0;
    for (uint32_t i : level) points += nodes[i].count;
    if (taken > 0 && taken + points > max_points) break;
    for (uint32_t i : level) lod.read_node(i, buf);
    taken += points;
    s.nodes += level.size();
    std::vector<uint32_t> next;
    for (uint32_t i : level) {
      const map::LodNode& n = nodes[i];
      uint32_t child = n.first_child;
      for (int k = 0; k < 8; ++k)
        if (n.child_mask & (1u << k)) next.push_back(child++);
    }
    level.swap(next);
  }
  s.xyz.reserve((buf.size() + 8) * 3);
  for (const map::LodPoint& p : buf) s.xyz.insert(s.xyz.end(), {p.x, p.y, p.z});
  for (int k = 0; k < 8; ++k)  // the tight bounds' corners (see the header)
    s.xyz.insert(s.xyz.end(), {k & 4 ? info.hi[0] : info.lo[0], k & 2 ? info.hi[1] : info.lo[1],
                               k & 1 ? info.hi[2] : info.lo[2]});
  if (info.has_colour) {
    s.rgb.reserve((buf.size() + 8) * 3);
    for (const map::LodPoint& p : buf) s.rgb.insert(s.rgb.end(), {p.r, p.g, p.b});
    s.rgb.resize((buf.size() + 8) * 3, 180);
  }
  if (info.has_confidence) {
    s.confidence.reserve(buf.size() + 8);
    for (const map::LodPoint& p : buf) s.confidence.push_back(p.confidence / 255.0f);
    s.confidence.resize(buf.size() + 8, 0.5f);
  }
  return s;
}

void check_lod_colour_mode(const map::LodOctree& lod, ColourMode mode) {
  if (mode == ColourMode::kFrame || mode == ColourMode::kChunk)
    throw Error(std::string("colour by ") + colour_mode_name(mode) + " needs the full cloud (--cloud), not --lod (the LOD " +
                lod.dir() + " stores no per-point " + colour_mode_name(mode) + " index)");
  if (mode == ColourMode::kConfidence && !lod.info().has_confidence)
    throw Error("colour by confidence: the LOD " + lod.dir() + " stores no confidence");
}

}  // namespace ffvo::viewer
