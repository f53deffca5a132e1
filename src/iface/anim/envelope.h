// The envelope that wraps an expression curve and an action (Wey & Zuffo 2000, section 4.1 and
// figure 5): zero before the start, a linear fade in, a hold (possibly infinite), a linear fade
// out, zero after.
#pragma once

#include <limits>

namespace iface::anim {

// An infinite duration (`inf` in the action language). Unit: seconds.
inline constexpr double kForever = std::numeric_limits<double>::infinity();

struct Envelope {
  double start = 0.0;      // Tst: the level is 0 before it. Unit: seconds (of the action's clock).
  double fade_in = 0.0;    // Tin: linear ramp 0 -> 1. Unit: seconds; finite, >= 0.
  double hold = kForever;  // Tdur: level 1. Unit: seconds; >= 0, may be kForever.
  double fade_out = 0.0;   // Tout: linear ramp 1 -> 0. Unit: seconds; finite, >= 0.

  // The level in [0, 1] at time t (same clock as start). Right-continuous at every edge: with
  // Tin = 0 the level is 1 at t = start; with Tout = 0 it is 0 at the end of the hold. At the end
  // of the hold it is 1 (the fade out has just begun), at the end of the fade out it is 0.
  double level(double t) const {
    if (!(t >= start)) return 0.0;
    double u = t - start;
    if (u < fade_in) return u / fade_in;
    u -= fade_in;
    if (u < hold) return 1.0;
    u -= hold;
    if (u < fade_out) return 1.0 - u / fade_out;
    return 0.0;
  }
  // When the fade out begins (kForever with an infinite hold). Unit: seconds.
  double fadeOutStart() const { return start + fade_in + hold; }
  // When the level returns to 0 for good (kForever with an infinite hold). Unit: seconds.
  double end() const { return fadeOutStart() + fade_out; }
};

}  // namespace iface::anim
