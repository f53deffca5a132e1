// One-dimensional gradient noise (K. Perlin, "An image synthesizer", SIGGRAPH 1985, with the
// quintic fade of "Improving noise", SIGGRAPH 2002). The paper (Wey & Zuffo 2000, section 4.1)
// uses Perlin noise to make blinking and breathing non-predictable yet controlled.
#pragma once

#include <cstdint>

namespace iface::anim {

// Perlin's improved fade curve 6t^5 - 15t^4 + 10t^3: 0 at 0, 1 at 1, first and second
// derivatives 0 at both ends (so the noise is C2).
constexpr double noiseFade(double t) {
  return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

// The gradient (slope) of the noise at the integer lattice point i, uniform in [-1, 1). It is
// picked by hashing (seed, i), in place of Perlin's 256-entry permutation table: same role, no
// table, and no period.
double noiseGradient(std::int64_t i, std::uint64_t seed);

// Gradient noise at x: with i = floor(x), f = x - i, g0 = noiseGradient(i), g1 = noiseGradient(i+1),
//   noise(x) = 2 * ((1 - s) * g0 * f + s * g1 * (f - 1)),  s = noiseFade(f).
// Properties: 0 at every integer; in [-1, 1] (the factor 2 maps the [-0.5, 0.5] range of the raw
// sum onto it, reached at f = 0.5 with g0 = 1, g1 = -1); C2 in x; deterministic for a seed.
double perlinNoise1(double x, std::uint64_t seed);

// A shift of the lattice in [0, 1) hashed from the seed. The noise curve evaluates
// perlinNoise1(F t + noiseOffset(seed), seed), so that noise entries of the same frequency (the
// Sneeze's roty and rotz) do not all pass through 0 at the same instants. Unit: lattice cells.
double noiseOffset(std::uint64_t seed);

}  // namespace iface::anim
