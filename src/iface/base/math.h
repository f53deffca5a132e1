// Small vector, rotation and matrix types for geometry, the rig and the exporters.
// Conventions follow VRML97: right-handed, rotations as (axis, angle in radians) with the
// right-hand rule (clause 5.8 SFRotation), column vectors, matrices stored column-major.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace iface {

struct Vec3 {
  float x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(float a, float b, float c) : x(a), y(b), z(c) {}
  float& operator[](int i) { return i == 0 ? x : i == 1 ? y : z; }
  float operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator-() const { return {-x, -y, -z}; }
  Vec3 operator*(float s) const { return {x * s, y * s, z * s}; }
  Vec3 operator/(float s) const { return {x / s, y / s, z / s}; }
  Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  Vec3& operator-=(const Vec3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  Vec3& operator*=(float s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  bool operator==(const Vec3&) const = default;
};

inline float dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(const Vec3& a) {
  float l = length(a);
  return l > 0 ? a / l : Vec3{0, 0, 0};
}
inline Vec3 mul(const Vec3& a, const Vec3& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }

// A unit quaternion (w + xi + yj + zk) for composing rotations.
struct Quat {
  double w = 1, x = 0, y = 0, z = 0;

  // From an SFRotation (axis need not be unit; a zero axis means no rotation).
  static Quat fromAxisAngle(double ax, double ay, double az, double angle) {
    double l = std::sqrt(ax * ax + ay * ay + az * az);
    if (l == 0 || angle == 0) return {};
    double s = std::sin(angle / 2) / l;
    return {std::cos(angle / 2), ax * s, ay * s, az * s};
  }
  // From a rotation vector (axis * angle).
  static Quat fromRotationVector(double rx, double ry, double rz) {
    double angle = std::sqrt(rx * rx + ry * ry + rz * rz);
    if (angle == 0) return {};
    return fromAxisAngle(rx / angle, ry / angle, rz / angle, angle);
  }
  Quat operator*(const Quat& o) const {
    return {w * o.w - x * o.x - y * o.y - z * o.z, w * o.x + x * o.w + y * o.z - z * o.y,
            w * o.y - x * o.z + y * o.w + z * o.x, w * o.z + x * o.y - y * o.x + z * o.w};
  }
  Quat conjugate() const { return {w, -x, -y, -z}; }
  Quat normalized() const {
    double l = std::sqrt(w * w + x * x + y * y + z * z);
    return l > 0 ? Quat{w / l, x / l, y / l, z / l} : Quat{};
  }
  // The rotation as axis and angle, angle in [0, pi] (axis (0,0,1) for no rotation).
  void toAxisAngle(double& ax, double& ay, double& az, double& angle) const {
    Quat q = normalized();
    if (q.w < 0) q = {-q.w, -q.x, -q.y, -q.z};  // the shorter way round
    double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
    if (s < 1e-12) {
      ax = 0;
      ay = 0;
      az = 1;
      angle = 0;
      return;
    }
    angle = 2 * std::atan2(s, q.w);
    ax = q.x / s;
    ay = q.y / s;
    az = q.z / s;
  }
  Vec3 rotate(const Vec3& v) const {
    Quat p{0, v.x, v.y, v.z};
    Quat r = (*this) * p * conjugate();
    return {static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.z)};
  }
};

// 4x4 matrix, column-major (m[col*4 + row]), acting on column vectors.
struct Mat4 {
  std::array<float, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

  static Mat4 identity() { return {}; }
  static Mat4 translation(const Vec3& t) {
    Mat4 r;
    r.m[12] = t.x;
    r.m[13] = t.y;
    r.m[14] = t.z;
    return r;
  }
  static Mat4 scale(const Vec3& s) {
    Mat4 r;
    r.m[0] = s.x;
    r.m[5] = s.y;
    r.m[10] = s.z;
    return r;
  }
  static Mat4 rotation(const Quat& q0) {
    Quat q = q0.normalized();
    double w = q.w, x = q.x, y = q.y, z = q.z;
    Mat4 r;
    r.m[0] = static_cast<float>(1 - 2 * (y * y + z * z));
    r.m[1] = static_cast<float>(2 * (x * y + w * z));
    r.m[2] = static_cast<float>(2 * (x * z - w * y));
    r.m[4] = static_cast<float>(2 * (x * y - w * z));
    r.m[5] = static_cast<float>(1 - 2 * (x * x + z * z));
    r.m[6] = static_cast<float>(2 * (y * z + w * x));
    r.m[8] = static_cast<float>(2 * (x * z + w * y));
    r.m[9] = static_cast<float>(2 * (y * z - w * x));
    r.m[10] = static_cast<float>(1 - 2 * (x * x + y * y));
    return r;
  }
  Mat4 operator*(const Mat4& o) const {
    Mat4 r;
    for (int c = 0; c < 4; ++c)
      for (int row = 0; row < 4; ++row) {
        float s = 0;
        for (int k = 0; k < 4; ++k) s += m[k * 4 + row] * o.m[c * 4 + k];
        r.m[c * 4 + row] = s;
      }
    return r;
  }
  Vec3 transformPoint(const Vec3& p) const {
    return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
            m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
  }
  Vec3 transformVector(const Vec3& v) const {
    return {m[0] * v.x + m[4] * v.y + m[8] * v.z, m[1] * v.x + m[5] * v.y + m[9] * v.z,
            m[2] * v.x + m[6] * v.y + m[10] * v.z};
  }
  // For normals: the inverse transpose of the upper 3x3 (returns false when singular).
  bool normalMatrix(std::array<float, 9>& out) const;
  bool inverse(Mat4& out) const;
};

// Clause 6.52 Transform: P' = T * C * R * SR * S * -SR * -C * P.
Mat4 vrmlTransform(const Vec3& translation, const Quat& rotation, const Vec3& scale, const Quat& scale_orientation,
                   const Vec3& center);

}  // namespace iface
