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

}  // namespace iface
