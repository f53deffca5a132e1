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
