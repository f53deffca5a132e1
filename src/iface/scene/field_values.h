// Field values as the math types: the readers every module that computes with a scene needs.
#pragma once

#include <vector>

#include "iface/base/math.h"
#include "iface/scene/field.h"

namespace iface {

// An SFVec3f or SFColor (zero when the value holds fewer than three numbers).
inline Vec3 vec3Of(const FieldValue& v) {
  const auto& f = v.floats();
  return f.size() >= 3 ? Vec3{f[0], f[1], f[2]} : Vec3{};
}

// An MFVec3f or MFColor, one Vec3 per element.
inline std::vector<Vec3> vec3sOf(const FieldValue& v) {
  const auto& f = v.floats();
  std::vector<Vec3> out;
  out.reserve(f.size() / 3);
  for (std::size_t i = 0; i + 2 < f.size(); i += 3) out.push_back({f[i], f[i + 1], f[i + 2]});
  return out;
}

// An SFRotation (axis, angle in radians; clause 5.8) as a quaternion (identity when the value holds
// fewer than four numbers).
inline Quat rotationOf(const FieldValue& v) {
  const auto& f = v.floats();
  return f.size() >= 4 ? Quat::fromAxisAngle(f[0], f[1], f[2], f[3]) : Quat{};
}

}  // namespace iface
