#include "ffvo/synth/city.h"

#include <cmath>

#include "ffvo/synth/rng.h"

namespace ffvo::synth {

namespace {
double spacing(const CityLayout& c, uint64_t axis, int i) {
  double u = double(hash_ints(c.seed, axis, uint64_t(int64_t(i))) >> 11) / 9007199254740992.0;
  return c.min_block + (c.max_block - c.min_block) * u;
}
}  // namespace

double CityLayout::x(int i) const {
  double s = 0;
  for (int k = 0; k < i; ++k) s += spacing(*this, 1, k);
  for (int k = i; k < 0; ++k) s -= spacing(*this, 1, k);
  return s;
}

double CityLayout::y(int j) const {
  double s = 0;
  for (int k = 0; k < j; ++k) s += spacing(*this, 2, k);
  for (int k = j; k < 0; ++k) s -= spacing(*this, 2, k);
  return s;
}

CityLayout make_layout(uint64_t seed, Split split) {
  CityLayout c;
  c.seed = seed;
  c.split = split;
  Rng rng(hash_ints(seed, 0x1a70u));
  c.lanes = rng.chance(0.6) ? 1 : 2;
  c.lane_width = rng.uniform(3.1, 3.7);
  c.parking_width = rng.chance(c.lanes == 1 ? 0.75 : 0.4) ? rng.uniform(2.0, 2.5) : 0.0;
  c.sidewalk_width = rng.uniform(2.5, 5.0);
  c.curb_height = rng.uniform(0.1, 0.18);
  c.min_block = rng.uniform(45, 65);
  c.max_block = c.min_block + rng.uniform(15, 50);
  c.height_scale = rng.uniform(0.6, 1.5);
  // Street bending: none in some cities; otherwise slopes up to ~0.35 (about 20 degrees).
  if (rng.chance(0.8)) {
    double wl1 = rng.uniform(160, 400), wl2 = rng.uniform(160, 400);
    c.warp.k1 = 2 * M_PI / wl1;
    c.warp.k2 = 2 * M_PI / wl2;
    c.warp.a1 = rng.uniform(0.0, 0.35) / c.warp.k1;
    c.warp.a2 = rng.uniform(0.0, 0.35) / c.warp.k2;
    c.warp.p1 = rng.uniform(0, 2 * M_PI);
    c.warp.p2 = rng.uniform(0, 2 * M_PI);
  }
  return c;
}

}  // namespace ffvo::synth
