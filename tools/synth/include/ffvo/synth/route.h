// Where the car drives: a walk over the street lattice (plan_route) turned into a dense,
// smooth path in world space (build_car_path): straight runs along streets, rounded 90-degree
// turns at intersections, the right-hand lane, and lane changes on multi-lane streets.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ffvo/synth/city.h"
#include "ffvo/synth/rng.h"

namespace ffvo::synth {

// The first three are the training routes (a seed draws among them). The others exist for the
// loop-closure evaluation (docs/synth.md "Revisit routes"): real revisits (figure8, blocks,
// return) and drives built to fool place recognition (repeated, palette).
enum class RouteKind { kStraight, kLoop, kCity, kFigure8, kBlocks, kReturn, kRepeated, kPalette };
RouteKind parse_route_kind(const std::string& name);  // throws ffvo::Error on an unknown name
const char* route_kind_name(RouteKind k);
// True for the evaluation routes: smaller blocks, a steadier drive (route_drive_style) and,
// for the adversarial ones, a city changed to look alike (apply_route_city).
bool is_revisit_route(RouteKind k);

// What a revisit route changes in the city: smaller blocks (laps fit a few hundred frames);
// `repeated`: one block and one street repeated everywhere, unbent; `palette`: one facade and
// one tint for every building. Leaves the training routes' cities untouched.
void apply_route_city(RouteKind kind, CityLayout* city);

// Lattice nodes (i, j); consecutive nodes are lattice neighbours, the walk never turns back,
// and its lattice length is at least `min_length_m`. Loop routes repeat one closed block
// circuit; city routes wander in a bounded district, so they revisit places.
std::vector<Eigen::Vector2i> plan_route(RouteKind kind, const CityLayout& city, double min_length_m,
                                        Rng& rng);

struct PathSample {
  double s;           // arc length along the car's path in world space, metres
  Eigen::Vector2d p;  // world position
  double heading;     // radians, world x axis = 0
  double curvature;   // 1/m, smoothed
  int edge;           // index of the route edge this sample lies on
};

struct CarPath {
  std::vector<PathSample> samples;      // every ~0.25 m
  std::vector<double> node_s;           // s where the path passes each interior route node
  std::vector<bool> node_turns;         // whether it turns there
  double length() const { return samples.empty() ? 0.0 : samples.back().s; }
  // Position, heading at arc length s (clamped to the path), linear between samples.
  PathSample at(double s) const;
};

CarPath build_car_path(const CityLayout& city, const std::vector<Eigen::Vector2i>& nodes, Rng& rng);

}  // namespace ffvo::synth
