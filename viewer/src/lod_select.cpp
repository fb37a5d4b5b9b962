// Node selection by screen-space error under a point budget (Potree's traversal): a priority
// queue of visible nodes, largest projected size first, each node's children queued only when
// the node is taken and its own lattice is still coarser than the point size on screen.
#include <algorithm>
#include <array>
#include <cmath>
#include <queue>

#include "ffvo/viewer/lod_view.h"

namespace ffvo::viewer {

namespace {

struct Box {
  Vec3 lo, hi;
};

// A node's cube clipped to the points' tight bounds: the root cube is enlarged and cubic, so
// for a long drive most of it is empty and must not count as "in view".
Box node_box(const map::LodInfo& info, const map::LodNode& n) {
  std::array<double, 3> lo, hi;
  map::lod_node_bounds(info, n, lo, hi);
  Box b;
  b.lo = {std::max(lo[0], double(info.lo[0])), std::max(lo[1], double(info.lo[1])),
          std::max(lo[2], double(info.lo[2]))};
  b.hi = {std::min(hi[0], double(info.hi[0])), std::min(hi[1], double(info.hi[1])),
          std::min(hi[2], double(info.hi[2]))};
  // A cube that misses the tight bounds (cannot hold points) keeps its own extent.
  if (b.lo.x > b.hi.x || b.lo.y > b.hi.y || b.lo.z > b.hi.z) b = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
  return b;
}

// False when all eight corners lie outside one clip plane. Clip coordinates are linear in the
// world position, so this is exact for the planes, also for corners behind a perspective eye.
bool in_view(const Mat4& m, const Box& b) {
  int outside[6] = {0, 0, 0, 0, 0, 0};
  for (int k = 0; k < 8; ++k) {
    const Vec3 p{k & 4 ? b.hi.x : b.lo.x, k & 2 ? b.hi.y : b.lo.y, k & 1 ? b.hi.z : b.lo.z};
    const auto q = transform(m, p);
    outside[0] += q[0] < -q[3];
    outside[1] += q[0] > q[3];
    outside[2] += q[1] < -q[3];
    outside[3] += q[1] > q[3];
    outside[4] += q[2] < -q[3];
    outside[5] += q[2] > q[3];
  }
  for (int i = 0; i < 6; ++i)
    if (outside[i] == 8) return false;
  return true;
}

double distance_to_box(Vec3 p, const Box& b) {
  const double dx = std::max({b.lo.x - p.x, 0.0, p.x - b.hi.x});
  const double dy = std::max({b.lo.y - p.y, 0.0, p.y - b.hi.y});
  const double dz = std::max({b.lo.z - p.z, 0.0, p.z - b.hi.z});
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// The eye in the world: the view matrix is [R | t] (column-major), the eye -R^T t.
Vec3 eye_of(const Mat4& v) {
  const double t0 = v[12], t1 = v[13], t2 = v[14];
  return {-(v[0] * t0 + v[1] * t1 + v[2] * t2), -(v[4] * t0 + v[5] * t1 + v[6] * t2),
          -(v[8] * t0 + v[9] * t1 + v[10] * t2)};
}

struct Candidate {
  double priority, tie;  // larger priority first; then smaller tie (distance), then index
  uint32_t index;
  bool operator<(const Candidate& o) const {
    if (priority != o.priority) return priority < o.priority;
    if (tie != o.tie) return tie > o.tie;
    return index > o.index;
  }
};

}  // namespace

LodSelection select_lod_nodes(const map::LodInfo& info, const std::vector<map::LodNode>& nodes,
                              const Camera& camera, const LodSelectOptions& opt) {
  LodSelection sel;
  if (nodes.empty() || camera.height < 1) return sel;
  const Mat4 m = camera.view_proj();
  // Pixels per world unit: proj[5] * H / 2 for an orthographic camera (= 1 / metres per pixel);
  // divided by the depth for a perspective one.
  const double focal_px = camera.proj[5] * camera.height * 0.5;
  const Vec3 eye = eye_of(camera.view);
  const Vec3 look{-camera.view[2], -camera.view[6], -camera.view[10]};
  const double near = camera.near > 0 ? camera.near : 1e-9;

  auto candidate = [&](uint32_t i, Candidate* c) {
    const Box b = node_box(info, nodes[i]);
    if (!in_view(m, b)) return false;
    const Vec3 centre = (b.lo + b.hi) * 0.5;
    const double radius = 0.5 * norm(b.hi - b.lo);
    if (camera.orthographic) {
      // Every node of a level has one size on screen; nearer the image centre goes first.
      const Vec3 off = centre - eye;
      const Vec3 across = off - look * dot(off, look);
      *c = {radius * focal_px, norm(across), i};
    } else {
      const double d = std::max(norm(centre - eye), near);
      *c = {radius * focal_px / d, d, i};
    }
    return true;
  };
  auto spacing_px = [&](uint32_t i) {
    const double s = map::lod_node_spacing(info, nodes[i]) * focal_px;
    if (camera.orthographic) return s;
    return s / std::max(distance_to_box(eye, node_box(info, nodes[i])), near);
  };

  std::priority_queue<Candidate> queue;
  Candidate c;
  if (candidate(0, &c)) queue.push(c);
  const size_t budget = opt.point_budget ? opt.point_budget : ~size_t(0);
  while (!queue.empty()) {
    const Candidate top = queue.top();
    queue.pop();
    const map::LodNode& n = nodes[top.index];
    if (!sel.nodes.empty() && sel.points + n.count > budget) break;  // Potree: the rest are smaller
    sel.nodes.push_back(top.index);
    sel.points += n.count;
    sel.deepest = std::max<uint32_t>(sel.deepest, n.level);
    if (!n.child_mask || !(spacing_px(top.index) > opt.min_spacing_px)) continue;
    uint32_t child = n.first_child;
    for (int k = 0; k < 8; ++k)
      if (n.child_mask & (1u << k)) {
        if (child < nodes.size() && candidate(child, &c)) queue.push(c);
        ++child;
      }
  }
  return sel;
}

}  // namespace ffvo::viewer
