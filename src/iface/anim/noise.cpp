#include "iface/anim/noise.h"

#include <cmath>

#include "iface/anim/random.h"

namespace iface::anim {

double noiseGradient(std::int64_t i, std::uint64_t seed) {
  return 2.0 * unitFromBits(hashCombine(seed, static_cast<std::uint64_t>(i))) - 1.0;
}

double noiseOffset(std::uint64_t seed) {
  constexpr std::uint64_t kSalt = 0x6E6F6973654F6666ull;  // "noiseOff": apart from the gradients' hashes
  return unitFromBits(hashCombine(seed ^ kSalt, 0));
}

double perlinNoise1(double x, std::uint64_t seed) {
  // From 2^52 on a double has no fraction: every x is a lattice point, where the noise is 0, and
  // the lattice index would no longer fit in an int64. NaN is 0 too (never a NaN weight).
  constexpr double kNoFraction = 4503599627370496.0;  // 2^52, unitless (curve phase)
  if (!(std::fabs(x) < kNoFraction)) return 0.0;
  double fl = std::floor(x);
  auto i = static_cast<std::int64_t>(fl);
  double f = x - fl;
  double s = noiseFade(f);
  double a = noiseGradient(i, seed) * f;
  double b = noiseGradient(i + 1, seed) * (f - 1.0);
  return 2.0 * (a + s * (b - a));
}

}  // namespace iface::anim
