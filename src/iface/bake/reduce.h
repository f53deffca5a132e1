// Keyframe reduction (shared by the glTF and VRML bakers): fewer keys, the same curve within a
// tolerance at every sampled frame.
#pragma once

#include <cstddef>
#include <vector>

namespace iface {

// Indices of the frames to keep (the first and last always) so that linear interpolation between
// kept frames stays within `tolerance` of every frame, for `components` values per frame (frames
// evenly spaced). Unit of tolerance: that of the values.
std::vector<std::size_t> reduceLinear(const std::vector<float>& values, std::size_t frames, std::size_t components,
                                      double tolerance);

// Keys by halving: the whole span [0, frames - 1] is kept as one segment while linear
// interpolation between its ends stays within `tolerance` of every frame in it (each component),
// else it is split at its middle frame (first + last) / 2 and each half is treated the same way.
// Every key is thus a point of one fixed binary subdivision of the frames, the same for every
// track of that many frames: the keys of tracks that move together mostly coincide, so the union
// of many tracks' keys stays close to the keys of one (reduceLinear's keys, chosen greedily from
// wherever the previous key fell, rarely coincide between tracks). Unit of tolerance: that of the
// values.
std::vector<std::size_t> reduceBisect(const std::vector<float>& values, std::size_t frames, std::size_t components,
                                      double tolerance);

// A pace for tracks that move along a path at a speed of their own (a smile fading in along an
// ease curve, a mouth opening and closing): the kept frames, and where each frame stands between
// them, so that the values at each frame are within `tolerance` of the straight line between the
// values of the kept frames around it, at the frame's own place along that line rather than at
// its place in time. Played through a ScalarInterpolator from time to these places, feeding the
// interpolator of the values (clause 4.10: an event cascade), the line needs a key only where the
// path turns, not where its speed changes (docs/vrml-bake.md, "Paced keys").
struct Pace {
  std::vector<std::size_t> keys;  // kept frames, increasing; the first and the last frame always
  // Each frame's place, in frames: keys[j] stands at keys[j]; places increase strictly.
  std::vector<double> place;
};
Pace reducePaced(const std::vector<float>& values, std::size_t frames, std::size_t components, double tolerance);

// Keys for another track of the same frames played at `pace`: linear interpolation by place
// between kept frames within `tolerance` of every frame. Kept frames are pace keys where they
// suffice (so that the keys of tracks on one pace coincide), else also frames between two pace
// keys, chosen by halving as reduceBisect does. The frames of `required` (increasing) are kept
// too, and no segment reaches past one: for tracks reduced together that must share the keys of
// others (a part's points, with the keys of the points on its seams).
std::vector<std::size_t> reduceOnPace(const std::vector<float>& values, std::size_t frames, std::size_t components,
                                      double tolerance, const Pace& pace,
                                      const std::vector<std::size_t>& required = {});

// The same for unit quaternions (x, y, z, w per frame) under spherical interpolation. Unit of
// tolerance: radians.
std::vector<std::size_t> reduceRotations(const std::vector<float>& quats, std::size_t frames, double tolerance);

// One set of keys for several tracks of the same frames: `components` linear values per frame,
// each within its own tolerance (tolerances[k], in that value's unit), and, when `quats` is given,
// unit quaternions (x, y, z, w per frame) within `rotation_tolerance` (radians). reduceLinear and
// reduceRotations are its one-kind cases.
std::vector<std::size_t> reduceJoint(const std::vector<float>& values, std::size_t components,
                                     const std::vector<double>& tolerances, const std::vector<float>* quats,
                                     double rotation_tolerance, std::size_t frames);

}  // namespace iface
