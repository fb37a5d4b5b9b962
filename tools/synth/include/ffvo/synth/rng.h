// A small deterministic random generator (splitmix64). The standard <random> distributions are
// implementation-defined, so they could change output between library versions; this one is
// the same everywhere, which is what "same seed -> byte-identical sequence" rests on.
#pragma once
#include <cstdint>

namespace ffvo::synth {

inline uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Hash of a few integers, for values that must not depend on the order things are drawn in
// (the width of street column i, say).
inline uint64_t hash_ints(uint64_t a, uint64_t b, uint64_t c = 0, uint64_t d = 0) {
  return mix64(mix64(mix64(mix64(a) ^ b) ^ c) ^ d);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(mix64(seed ^ 0x5eed5eed5eedULL)) {}
  uint64_t next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return mix64(state_);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int range(int lo, int hi) { return lo + int(next() % uint64_t(hi - lo + 1)); }  // [lo, hi]
  bool chance(double p) { return uniform() < p; }
  // A child generator whose stream does not depend on how much of this one is used later.
  Rng fork(uint64_t salt) { return Rng(hash_ints(next(), salt)); }

 private:
  uint64_t state_;
};

}  // namespace ffvo::synth
