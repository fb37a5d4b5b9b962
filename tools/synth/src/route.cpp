#include "ffvo/synth/route.h"

#include <algorithm>
#include <cmath>

#include "ffvo/runtime/error.h"

namespace ffvo::synth {

using Eigen::Vector2d;
using Eigen::Vector2i;

RouteKind parse_route_kind(const std::string& name) {
  if (name == "straight") return RouteKind::kStraight;
  if (name == "loop") return RouteKind::kLoop;
  if (name == "city") return RouteKind::kCity;
  if (name == "figure8") return RouteKind::kFigure8;
  if (name == "blocks") return RouteKind::kBlocks;
  if (name == "return") return RouteKind::kReturn;
  if (name == "repeated") return RouteKind::kRepeated;
  if (name == "palette") return RouteKind::kPalette;
  throw Error("synth: unknown route '" + name +
              "' (expected straight, loop, city, figure8, blocks, return, repeated or palette)");
}

bool is_revisit_route(RouteKind k) {
  return k != RouteKind::kStraight && k != RouteKind::kLoop && k != RouteKind::kCity;
}

void apply_route_city(RouteKind kind, CityLayout* c) {
  if (!is_revisit_route(kind)) return;
  c->min_block = 36;  // laps of a few hundred metres: a figure eight is 8 blocks
  c->max_block = 44;
  if (kind == RouteKind::kRepeated) {
    c->min_block = c->max_block = 40;  // every block the same size ...
    c->repeat_period = 1;              // ... and the same contents
    c->warp = Warp();                  // unbent, so no block differs by its curvature
  }
  if (kind == RouteKind::kPalette) c->single_facade = true;
}

const char* route_kind_name(RouteKind k) {
  switch (k) {
    case RouteKind::kStraight: return "straight";
    case RouteKind::kLoop: return "loop";
    case RouteKind::kCity: return "city";
    case RouteKind::kFigure8: return "figure8";
    case RouteKind::kBlocks: return "blocks";
    case RouteKind::kReturn: return "return";
    case RouteKind::kRepeated: return "repeated";
    case RouteKind::kPalette: return "palette";
  }
  return "?";
}

namespace {

Vector2d node_pos(const CityLayout& c, const Vector2i& n) { return {c.x(n.x()), c.y(n.y())}; }

double edge_length(const CityLayout& c, const Vector2i& a, const Vector2i& b) {
  return (node_pos(c, b) - node_pos(c, a)).norm();
}

double wrap_angle(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a < -M_PI) a += 2 * M_PI;
  return a;
}

}  // namespace

std::vector<Vector2i> plan_route(RouteKind kind, const CityLayout& city, double min_length_m,
                                 Rng& rng) {
  std::vector<Vector2i> nodes = {{0, 0}};
  double length = 0;
  auto push = [&](Vector2i n) {
    length += edge_length(city, nodes.back(), n);
    nodes.push_back(n);
  };
  // Headings as lattice steps, counter-clockwise.
  const Vector2i dirs[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  int heading = rng.range(0, 3);
  if (kind == RouteKind::kStraight) {
    while (length < min_length_m) push(nodes.back() + dirs[heading]);
  } else if (kind == RouteKind::kLoop) {
    // One block circuit of a x b cells, driven again and again.
    int a = rng.range(1, 2), b = rng.range(1, 2);
    int turn = rng.chance(0.5) ? 1 : 3;  // left or right turns
    std::vector<Vector2i> lap;
    int h = heading;
    Vector2i p(0, 0);
    for (int side = 0; side < 4; ++side) {
      int n = (side % 2 == 0) ? a : b;
      for (int k = 0; k < n; ++k) {
        p += dirs[h];
        lap.push_back(p);
      }
      h = (h + turn) % 4;
    }
    while (length < min_length_m)
      for (const auto& n : lap) push(n);
  } else if (kind == RouteKind::kFigure8 || kind == RouteKind::kBlocks || kind == RouteKind::kPalette) {
    // Fixed laps of lattice steps, as turns relative to the start heading (0 ahead, 1 left,
    // 2 back, 3 right; mirrored for right-handed drives), repeated until long enough.
    //   figure8: two diagonal blocks, crossing straight over their shared corner;
    //   blocks:  around a 2x1 rectangle, then around its first block again (the inner street
    //            is new, the others are re-driven in the same direction);
    //   palette: a staircase over ever new streets (never revisits).
    static const int figure8[] = {0, 1, 1, 0, 3, 2, 2, 3};
    static const int blocks[] = {0, 0, 1, 2, 2, 3, 0, 1, 2, 3};
    static const int palette[] = {0, 0, 1};
    const int* lap = kind == RouteKind::kFigure8 ? figure8 : kind == RouteKind::kBlocks ? blocks : palette;
    const size_t n = kind == RouteKind::kFigure8 ? 8 : kind == RouteKind::kBlocks ? 10 : 3;
    const bool mirror = rng.chance(0.5);
    while (length < min_length_m)
      for (size_t k = 0; k < n; ++k) {
        int rel = lap[k];
        if (mirror && rel % 2 == 1) rel = 4 - rel;
        push(nodes.back() + dirs[(heading + rel) % 4]);
      }
  } else if (kind == RouteKind::kReturn) {
    // Down a street for about half the drive, around one block (right, right, right), then
    // back along the same street in the opposite direction, past the start. The car keeps to
    // the right-hand lane, so the return sees the street from the other lane and direction.
    // A revisit route cruises at 8-11 m/s (route_drive_style) and slows for its turns, so the
    // planned length (which assumes 15 m/s) is about 1.75x what is driven: half the drive is
    // a 3.5th of it.
    double out = 0;
    while (out < min_length_m / 3.5) {
      out += edge_length(city, nodes.back(), nodes.back() + dirs[heading]);
      push(nodes.back() + dirs[heading]);
    }
    for (int turn = 0; turn < 3; ++turn) {
      heading = (heading + 3) % 4;
      push(nodes.back() + dirs[heading]);
    }
    heading = (heading + 1) % 4;
    while (length < min_length_m) push(nodes.back() + dirs[heading]);
  } else if (kind == RouteKind::kRepeated) {
    while (length < min_length_m) push(nodes.back() + dirs[heading]);
  } else {
    // A bounded district: the walk must turn at its edges, so it comes back to places.
    const int R = 2;
    while (length < min_length_m) {
      int choice[3] = {heading, (heading + 1) % 4, (heading + 3) % 4};
      double u = rng.uniform();
      int first = u < 0.5 ? 0 : (u < 0.75 ? 1 : 2);
      int chosen = -1;
      for (int k = 0; k < 3 && chosen < 0; ++k) {
        int h = choice[(first + k) % 3];
        Vector2i n = nodes.back() + dirs[h];
        if (std::abs(n.x()) <= R && std::abs(n.y()) <= R) chosen = h;
      }
      if (chosen < 0) chosen = choice[1];  // cannot happen inside a square district
      heading = chosen;
      push(nodes.back() + dirs[heading]);
    }
  }
  return nodes;
}

PathSample CarPath::at(double s) const {
  if (samples.empty()) throw Error("synth: empty car path");
  if (s <= samples.front().s) return samples.front();
  if (s >= samples.back().s) return samples.back();
  auto it = std::lower_bound(samples.begin(), samples.end(), s,
                             [](const PathSample& p, double v) { return p.s < v; });
  const PathSample& b = *it;
  const PathSample& a = *(it - 1);
  double t = (s - a.s) / std::max(1e-9, b.s - a.s);
  PathSample r = a;
  r.s = s;
  r.p = a.p + t * (b.p - a.p);
  r.heading = a.heading + t * wrap_angle(b.heading - a.heading);
  r.curvature = a.curvature + t * (b.curvature - a.curvature);
  return r;
}

CarPath build_car_path(const CityLayout& city, const std::vector<Vector2i>& nodes, Rng& rng) {
  if (nodes.size() < 2) throw Error("synth: a route needs at least two nodes");
  const size_t n_edges = nodes.size() - 1;
  std::vector<Vector2d> dir(n_edges);
  double shortest = 1e30;
  for (size_t k = 0; k < n_edges; ++k) {
    Vector2d d = node_pos(city, nodes[k + 1]) - node_pos(city, nodes[k]);
    shortest = std::min(shortest, d.norm());
    dir[k] = d.normalized();
  }
  const double fillet = std::min(city.lanes * city.lane_width + 5.0, 0.4 * shortest);
  std::vector<bool> turns(nodes.size(), false);
  for (size_t k = 1; k + 1 < nodes.size(); ++k) turns[k] = dir[k - 1].dot(dir[k]) < 0.5;

  // Lattice-space centreline as samples (point, unit tangent, edge, sigma).
  struct Centre { Vector2d c, t; int edge; double sigma; };
  std::vector<Centre> centre;
  std::vector<double> node_sigma(nodes.size(), 0.0);
  const double step = 0.25;
  double sigma = 0;
  auto line = [&](Vector2d a, Vector2d b, int edge) {
    double len = (b - a).norm();
    int n = std::max(1, int(std::ceil(len / step)));
    Vector2d t = (b - a) / std::max(len, 1e-9);
    for (int i = 0; i < n; ++i) {
      centre.push_back({a + (b - a) * (double(i) / n), t, edge, sigma});
      sigma += len / n;
    }
  };
  for (size_t k = 0; k < n_edges; ++k) {
    Vector2d A = node_pos(city, nodes[k]) + (turns[k] ? fillet : 0.0) * dir[k];
    Vector2d B = node_pos(city, nodes[k + 1]) - (turns[k + 1] ? fillet : 0.0) * dir[k];
    line(A, B, int(k));
    if (k + 1 < n_edges && turns[k + 1]) {
      // Quarter circle from B to the start of the next edge.
      double cross = dir[k].x() * dir[k + 1].y() - dir[k].y() * dir[k + 1].x();
      Vector2d left(-dir[k].y(), dir[k].x());
      Vector2d centre_pt = B + (cross > 0 ? 1.0 : -1.0) * fillet * left;
      double a0 = std::atan2(B.y() - centre_pt.y(), B.x() - centre_pt.x());
      double sweep = (cross > 0 ? 1.0 : -1.0) * M_PI / 2;
      double len = fillet * M_PI / 2;
      int n = std::max(2, int(std::ceil(len / step)));
      for (int i = 0; i < n; ++i) {
        double a = a0 + sweep * double(i) / n;
        Vector2d p = centre_pt + fillet * Vector2d(std::cos(a), std::sin(a));
        Vector2d t = (cross > 0 ? 1.0 : -1.0) * Vector2d(-std::sin(a), std::cos(a));
        if (i == n / 2) node_sigma[k + 1] = sigma;
        centre.push_back({p, t, int(k), sigma});
        sigma += len / n;
      }
    } else if (k + 1 < n_edges) {
      node_sigma[k + 1] = sigma;
    }
  }
  const Vector2d last = node_pos(city, nodes.back());
  centre.push_back({last, dir.back(), int(n_edges - 1), sigma});

  // Lateral offset to the right of the centreline: the lane centre, with lane changes on
  // multi-lane streets, each a smooth 30 m manoeuvre on a straight part of an edge.
  auto lane_offset = [&](int lane) { return (city.lanes - 0.5 - lane) * city.lane_width; };
  struct Change { double start, from, to; };
  std::vector<Change> changes;
  int lane = 0;
  if (city.lanes > 1) {
    double edge_start = 0;
    for (size_t k = 0; k < n_edges; ++k) {
      double edge_end = (k + 1 < n_edges) ? node_sigma[k + 1] : sigma;
      double free_lo = edge_start + 25, free_hi = edge_end - 25 - 30;
      if (free_hi > free_lo && rng.chance(0.5)) {
        int to = 1 - lane;
        changes.push_back({rng.uniform(free_lo, free_hi), lane_offset(lane), lane_offset(to)});
        lane = to;
      }
      edge_start = edge_end;
    }
  }
  const double change_len = 30.0;
  auto offset_at = [&](double sg) {
    double off = lane_offset(0);
    for (const auto& c : changes) {
      if (sg < c.start) break;
      double t = std::min(1.0, (sg - c.start) / change_len);
      off = c.from + (c.to - c.from) * t * t * (3 - 2 * t);
    }
    return off;
  };

  CarPath path;
  path.samples.reserve(centre.size());
  double s = 0;
  size_t node_k = 1;
  for (size_t i = 0; i < centre.size(); ++i) {
    const Centre& c = centre[i];
    Vector2d right(c.t.y(), -c.t.x());
    Vector2d q = c.c + offset_at(c.sigma) * right;
    Vector2d w = city.warp.apply(q);
    if (i > 0) s += (w - path.samples.back().p).norm();
    path.samples.push_back({s, w, 0.0, 0.0, c.edge});
    while (node_k + 1 < nodes.size() && node_sigma[node_k] <= c.sigma) {
      path.node_s.push_back(s);
      path.node_turns.push_back(turns[node_k]);
      ++node_k;
    }
  }
  // Headings from neighbours, curvature over a +-2 m window.
  const size_t N = path.samples.size();
  for (size_t i = 0; i < N; ++i) {
    size_t a = i == 0 ? 0 : i - 1, b = std::min(N - 1, i + 1);
    Vector2d d = path.samples[b].p - path.samples[a].p;
    path.samples[i].heading = std::atan2(d.y(), d.x());
  }
  const size_t W = 8;
  for (size_t i = 0; i < N; ++i) {
    size_t a = i >= W ? i - W : 0, b = std::min(N - 1, i + W);
    double ds = path.samples[b].s - path.samples[a].s;
    path.samples[i].curvature =
        ds > 1e-6 ? wrap_angle(path.samples[b].heading - path.samples[a].heading) / ds : 0.0;
  }
  return path;
}

}  // namespace ffvo::synth
