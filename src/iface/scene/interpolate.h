// VRML97 interpolators and TimeSensor timing evaluated the way a browser does (clauses 4.6.8,
// 6.31, 6.36, 6.37, 6.39, 6.14, 6.15, 6.50): the reference the converters are checked against.
#pragma once

#include <array>
#include <vector>

#include "iface/base/math.h"

namespace iface {

// The linear interpolation of clause 4.6.8 for `comps` values per key: below the first key the
// first value, above the last the last; keys must be non-decreasing. `key_values` holds
// key.size() * comps numbers (CoordinateInterpolator: comps = 3 * points).
std::vector<float> interpolateLinear(const std::vector<float>& key, const std::vector<float>& key_values,
                                     std::size_t comps, float fraction);

// OrientationInterpolator (clause 6.32): spherical linear interpolation along the shortest arc.
// key_values holds 4 numbers (axis, angle) per key. Returns axis-angle.
std::array<float, 4> interpolateOrientation(const std::vector<float>& key, const std::vector<float>& key_values,
                                            float fraction);

// TimeSensor (clause 6.50): fraction_changed at time `t` (seconds) for a sensor enabled since
// `start_time` with the given cycleInterval and loop (stopTime ignored): ((t - start) mod cycle) /
// cycle while looping; 1 after the first cycle otherwise; 0 before start.
float timeSensorFraction(double t, double start_time, double cycle_interval, bool loop);

}  // namespace iface
