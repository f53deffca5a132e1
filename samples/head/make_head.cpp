// make_head OUT_DIR: writes the project's sample head (docs/sample-head.md) — canonical.wrl, the
// paper's 17 Basic Library of Expressions files (Wey & Zuffo 2000, section 3) and order.txt.
//
// The head is built in the spirit of Parke's parametric face (1974): a skin surface cast from a
// smooth union of ellipsoids (skull, face, jaw, chin, cheeks, brow ridge, nose, neck) with eye
// sockets pressed in, a mouth that is a real slit in the surface, lips, teeth and a mouth cavity,
// eyelids as their own meshes, eyes as spheres in their own Transforms, eyebrows in their own
// Transforms, ears, and the whole head in a Transform that pivots at the neck. Every expression
// file is the canonical scene with some numbers changed: vertex positions moved by smooth fields
// (so nothing cracks), or a Transform's rotation.
//
// Coordinates: +Y up, the face looks down +Z toward the viewer, +X is the character's left.
// Unit: one unit is about 11 cm (the head is 2.1 units from chin to crown). Angles in radians.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "exporters/vrml/writer.h"
#include "iface/base/file_io.h"
#include "iface/base/math.h"
#include "iface/scene/node.h"

namespace iface {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kDeg = kPi / 180.0f;  // radians per degree

// ---------------------------------------------------------------------------------------------
// Small helpers.

float clamp01(float t) {
  return std::clamp(t, 0.0f, 1.0f);
}
float smoothstep(float e0, float e1, float x) {
  float t = clamp01((x - e0) / (e1 - e0));
  return t * t * (3 - 2 * t);
}
float mix(float a, float b, float t) {
  return a + (b - a) * t;
}
Vec3 mix(const Vec3& a, const Vec3& b, float t) {
  return a + (b - a) * t;
}
float sq(float x) {
  return x * x;
}
// A Gaussian bump of the given radii around a centre (1 at the centre).
float bump2(float x, float y, float cx, float cy, float rx, float ry) {
  return std::exp(-(sq((x - cx) / rx) + sq((y - cy) / ry)));
}
float bump3(const Vec3& p, const Vec3& c, const Vec3& r) {
  return std::exp(-(sq((p.x - c.x) / r.x) + sq((p.y - c.y) / r.y) + sq((p.z - c.z) / r.z)));
}
Vec3 rotateAbout(const Vec3& p, const Vec3& pivot, const Vec3& axis, float angle) {
  if (angle == 0) return p;
  return Quat::fromAxisAngle(axis.x, axis.y, axis.z, angle).rotate(p - pivot) + pivot;
}

// Signed distance estimates (negative inside) and smooth blends (polynomial smooth minimum).
float sdEllipsoid(const Vec3& p, const Vec3& c, const Vec3& r) {
  Vec3 q = p - c;
  float k0 = length(Vec3{q.x / r.x, q.y / r.y, q.z / r.z});
  float k1 = length(Vec3{q.x / (r.x * r.x), q.y / (r.y * r.y), q.z / (r.z * r.z)});
  return k1 > 0 ? k0 * (k0 - 1) / k1 : -std::min({r.x, r.y, r.z});
}
float sdCapsule(const Vec3& p, const Vec3& a, const Vec3& b, float r) {
  Vec3 pa = p - a, ba = b - a;
  float h = std::clamp(dot(pa, ba) / dot(ba, ba), 0.0f, 1.0f);
  return length(pa - ba * h) - r;
}
float smin(float a, float b, float k) {
  float h = std::max(k - std::fabs(a - b), 0.0f) / k;
  return std::min(a, b) - h * h * k * 0.25f;
}

// ---------------------------------------------------------------------------------------------
// The measurements of the face. Units: see the file comment.

constexpr float kEyeX = 0.30f;  // eye centres at +-kEyeX
constexpr float kEyeY = 0.17f;
constexpr float kEyeRadius = 0.118f;  // eyeball
constexpr float kLidRadius = 0.128f;  // the eyelids' sphere, just outside the eyeball
constexpr float kMouthY = -0.50f;     // the mouth line at the centre
constexpr float kMouthHalfWidth = 0.22f;
constexpr float kBrowY = 0.375f;

// The skull and face as a smooth union of simple solids (negative inside).
float headField(const Vec3& p) {
  float d = sdEllipsoid(p, {0, 0.22f, -0.12f}, {0.72f, 0.92f, 0.95f});            // cranium
  d = smin(d, sdEllipsoid(p, {0, -0.34f, 0.10f}, {0.53f, 0.56f, 0.64f}), 0.16f);  // face
  d = smin(d, sdEllipsoid(p, {0, -0.56f, 0.02f}, {0.47f, 0.34f, 0.56f}), 0.12f);  // jaw
  d = smin(d, sdEllipsoid(p, {0, -0.80f, 0.46f}, {0.20f, 0.13f, 0.19f}), 0.10f);  // chin
  for (float s : {-1.0f, 1.0f}) {
    d = smin(d, sdEllipsoid(p, {s * 0.34f, -0.08f, 0.45f}, {0.22f, 0.19f, 0.28f}), 0.10f);  // cheek
  }
  d = smin(d, sdEllipsoid(p, {0, kBrowY - 0.01f, 0.55f}, {0.56f, 0.10f, 0.26f}), 0.08f);  // brow ridge
  d = smin(d, sdEllipsoid(p, {0, -0.50f, 0.50f}, {0.30f, 0.20f, 0.245f}), 0.07f);         // muzzle
  d = smin(d, sdCapsule(p, {0, -2.4f, -0.14f}, {0, -0.55f, -0.16f}, 0.37f), 0.16f);       // neck
  // The nose: a bridge, a body filling it down to the face, a tip and two wings (alae).
  float nose = sdCapsule(p, {0, 0.17f, 0.745f}, {0, -0.12f, 0.925f}, 0.046f);
  nose = smin(nose, sdEllipsoid(p, {0, -0.13f, 0.80f}, {0.075f, 0.12f, 0.15f}), 0.04f);
  nose = smin(nose, sdEllipsoid(p, {0, -0.155f, 0.915f}, {0.068f, 0.062f, 0.070f}), 0.05f);
  for (float s : {-1.0f, 1.0f})
    nose = smin(nose, sdEllipsoid(p, {s * 0.085f, -0.195f, 0.82f}, {0.056f, 0.046f, 0.064f}), 0.04f);
  d = smin(d, nose, 0.06f);
  return d;
}

// Where the ray from `origin` along `dir` first leaves the head field.
Vec3 castRay(const Vec3& origin, const Vec3& dir) {
  constexpr float kStep = 0.01f;  // units
  float t0 = 0, t1 = kStep;
  while (t1 < 4 && headField(origin + dir * t1) < 0) {
    t0 = t1;
    t1 += kStep;
  }
  for (int i = 0; i < 40; ++i) {
    float tm = (t0 + t1) / 2;
    (headField(origin + dir * tm) < 0 ? t0 : t1) = tm;
  }
  return origin + dir * ((t0 + t1) / 2);
}

// The surface's depth along -Z at (x, y), for parts laid onto the face (brows, lips).
float frontDepthOfField(float x, float y) {
  float z0 = -0.2f, z1 = 1.5f;  // inside, outside
  for (int i = 0; i < 50; ++i) {
    float zm = (z0 + z1) / 2;
    (headField({x, y, zm}) < 0 ? z0 : z1) = zm;
  }
  return (z0 + z1) / 2;
}

// The eye sockets: the skin is pressed back toward each eye's centre plane, so the eyeball and
// the lids show in front of it (d is the distance from the eye's axis over the lid radius).
float eyeCentreZ(float x) {
  return frontDepthOfField(x, kEyeY) - 0.85f * kEyeRadius;
}
float socketDepth(const Vec3& p, float eye_z) {
  float best = p.z;
  for (float s : {-1.0f, 1.0f}) {
    float d = std::sqrt(sq((p.x - s * kEyeX) / (1.08f * kLidRadius)) + sq((p.y - kEyeY) / (0.98f * kLidRadius)));
    // Outside the socket the floor rises far above any skin, so the minimum leaves the skin alone.
    float floor_z =
        eye_z - 0.3f * kEyeRadius + 1.6f * kLidRadius * smoothstep(0.58f, 1.04f, d) + 4.0f * smoothstep(1.04f, 1.5f, d);
    best = smin(best, floor_z, 0.03f);
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Meshes and the face.

struct Mesh {
  std::string name;  // DEF of the Shape; the Coordinate is name + "Coord"
  std::vector<Vec3> points;
  std::vector<std::vector<std::int32_t>> faces;
  std::vector<std::int8_t> side;  // mouth side per point: +1 upper, -1 lower, 0 neither
  std::vector<Vec3> palette;      // Color node colours (empty: none)
  std::vector<std::int32_t> color_index;
  bool color_per_vertex = true;
  std::string material;  // DEF of the Material
  float crease = 1.5f;   // radians
  bool solid = true;
};

struct Face {
  std::vector<Mesh> meshes;
  Quat head, left_eye, right_eye, left_brow, right_brow;
  Vec3 left_eye_pos, right_eye_pos, left_brow_pivot, right_brow_pivot;
  Vec3 neck_pivot{0, -1.22f, -0.15f};
  Vec3 lip_color{0.70f, 0.33f, 0.33f};  // LipMaterial's diffuseColor (the lips have no Color node)
};

int meshIndex(const Face& f, const std::string& name) {
  for (std::size_t i = 0; i < f.meshes.size(); ++i)
    if (f.meshes[i].name == name) return static_cast<int>(i);
  std::fprintf(stderr, "make_head: internal error: no mesh %s\n", name.c_str());
  std::exit(1);
}

// Turns every face so the mesh's normals point away from `inside` (on the whole).
void orientOutward(Mesh& m, const Vec3& inside) {
  double score = 0;
  for (const auto& f : m.faces) {
    Vec3 c, n;
    for (std::size_t k = 0; k < f.size(); ++k) {
      const Vec3& a = m.points[static_cast<std::size_t>(f[k])];
      const Vec3& b = m.points[static_cast<std::size_t>(f[(k + 1) % f.size()])];
      n += cross(a, b);
      c += a;
    }
    c = c / static_cast<float>(f.size());
    score += dot(n, c - inside);
  }
  if (score < 0)
    for (auto& f : m.faces) std::reverse(f.begin(), f.end());
}

// Turns every face of a closed mesh (built with one consistent winding) so its signed volume is
// positive, that is, its normals point out.
void orientClosed(Mesh& m) {
  double volume = 0;
  for (const auto& f : m.faces)
    for (std::size_t k = 1; k + 1 < f.size(); ++k) {
      const Vec3& a = m.points[static_cast<std::size_t>(f[0])];
      const Vec3& b = m.points[static_cast<std::size_t>(f[k])];
      const Vec3& c = m.points[static_cast<std::size_t>(f[k + 1])];
      volume += dot(a, cross(b, c));
    }
  if (volume < 0)
    for (auto& f : m.faces) std::reverse(f.begin(), f.end());
}

// Quads over a grid of rows x cols points; wrap joins the last column to the first.
void gridFaces(Mesh& m, int base, int rows, int cols, bool wrap) {
  const int ccount = wrap ? cols : cols - 1;
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c < ccount; ++c) {
      int c1 = (c + 1) % cols;
      m.faces.push_back(
          {base + r * cols + c, base + r * cols + c1, base + (r + 1) * cols + c1, base + (r + 1) * cols + c});
    }
}

// ---- The skin --------------------------------------------------------------------------------

struct SkinLayout {
  int cols = 0, rows = 0;
  int mouth_row = 0;
  std::vector<int> slit_cols;   // columns of the mouth row split into an upper and a lower point
  std::vector<int> slit_lower;  // the lower point's index, per slit column
};

// Parameters along the rows and columns, denser over the face.
std::vector<float> warpedAngles(int n, float lo, float hi, float focus, float width, float gain) {
  // Density 1 + gain * gaussian(focus, width); angles at equal steps of its integral.
  const int kFine = 4000;
  std::vector<float> cum(kFine + 1, 0);
  for (int i = 1; i <= kFine; ++i) {
    float a = lo + (hi - lo) * (i - 0.5f) / kFine;
    cum[static_cast<std::size_t>(i)] =
        cum[static_cast<std::size_t>(i - 1)] + 1 + gain * std::exp(-sq((a - focus) / width));
  }
  std::vector<float> out;
  for (int k = 0; k < n; ++k) {
    float target = cum.back() * static_cast<float>(k) / static_cast<float>(n - 1);
    auto it = std::lower_bound(cum.begin(), cum.end(), target);
    std::size_t i = static_cast<std::size_t>(it - cum.begin());
    float a = lo + (hi - lo) * static_cast<float>(i) / kFine;
    out.push_back(k == 0 ? lo : k == n - 1 ? hi : a);
  }
  return out;
}

constexpr Vec3 kRayOrigin{0, 0.0f, -0.10f};

Vec3 rayDir(float theta, float phi) {
  return {std::cos(theta) * std::sin(phi), std::sin(theta), std::cos(theta) * std::cos(phi)};
}

// How much of a skin point is hair (0 skin, 1 hair): above a soft hairline that runs round the
// head over the forehead, the temples, above the ears and down the nape.
float hairShare(const Vec3& p) {
  float phi = std::atan2(p.x, p.z);  // 0 in front
  float a = std::fabs(phi);
  // The hairline's height around the head: the forehead, the temples, above the ears, the nape.
  float line = a < 0.55f   ? mix(0.70f, 0.80f, smoothstep(0.0f, 0.55f, a))
               : a < 1.55f ? mix(0.80f, 0.30f, smoothstep(0.55f, 1.55f, a))
                           : mix(0.30f, -0.62f, smoothstep(1.55f, 2.6f, a));
  // The edge is soft, and softer round the back where the points are further apart.
  float soft = mix(0.045f, 0.13f, smoothstep(0.4f, 1.8f, a));
  return smoothstep(line - soft, line + soft, p.y);
}

// Skin colour: skin, hair above the hairline, a blush on the cheeks, dark nostrils.
Vec3 skinColor(const Vec3& p) {
  const Vec3 skin{0.87f, 0.66f, 0.54f}, hair{0.24f, 0.15f, 0.09f}, blush{0.86f, 0.55f, 0.50f};
  float h = hairShare(p);
  Vec3 c = mix(skin, blush,
               0.30f * (bump2(p.x, p.y, 0.40f, -0.22f, 0.13f, 0.10f) + bump2(p.x, p.y, -0.40f, -0.22f, 0.13f, 0.10f)));
  // Nostrils, on the underside of the nose.
  float n = 0;
  for (float s : {-1.0f, 1.0f})
    n += bump2(p.x, p.y, s * 0.052f, -0.232f, 0.024f, 0.016f) * smoothstep(0.78f, 0.84f, p.z);
  c = mix(c, Vec3{0.30f, 0.16f, 0.14f}, clamp01(n));
  return mix(c, hair, h);
}

Mesh makeSkin(SkinLayout& lay) {
  Mesh m;
  m.name = "Skin";
  m.material = "SkinMaterial";
  m.crease = 1.6f;
  const int cols = 92;
  // Rows of rays from just below the crown (the crown is one extra point) down under the chin;
  // below them, the neck as horizontal rings cast out from the neck's axis.
  std::vector<float> theta = warpedAngles(50, 1.50f, -1.12f, -0.18f, 0.45f, 2.2f);
  // Put one row exactly on the mouth line: the row angle whose ray meets y = kMouthY in front.
  float lo = -0.9f, hi = 0.0f;
  for (int i = 0; i < 40; ++i) {
    float mid = (lo + hi) / 2;
    (castRay(kRayOrigin, rayDir(mid, 0)).y < kMouthY ? lo : hi) = mid;
  }
  const float mouth_theta = (lo + hi) / 2;
  std::size_t nearest = 0;
  for (std::size_t i = 0; i < theta.size(); ++i)
    if (std::fabs(theta[i] - mouth_theta) < std::fabs(theta[nearest] - mouth_theta)) nearest = i;
  theta[nearest] = mouth_theta;
  lay.mouth_row = static_cast<int>(nearest);
  std::vector<float> phi;
  for (int c = 0; c < cols; ++c) {
    // Denser in front (phi = 0): phi = pi (s - 0.55 sin(pi s) / pi), s in [-1, 1).
    float s = -1 + 2 * static_cast<float>(c) / cols;
    phi.push_back(kPi * (s - 0.55f * std::sin(kPi * s) / kPi));
  }
  lay.cols = cols;
  // The crown point, then the rows.
  m.points.push_back(castRay(kRayOrigin, {0, 1, 0}));
  for (float th : theta)
    for (float ph : phi) m.points.push_back(castRay(kRayOrigin, rayDir(th, ph)));
  float lowest = 0;
  for (std::size_t i = m.points.size() - phi.size(); i < m.points.size(); ++i) lowest = std::min(lowest, m.points[i].y);
  // The skin's neck ends a little below the pivot; the Neck mesh (outside the Head Transform)
  // carries on down, so the head turns on a neck that stays put.
  const int kNeckRings = 3;
  const float neck_bottom = -1.36f;  // units
  for (int k = 1; k <= kNeckRings; ++k) {
    float y = mix(lowest - 0.06f, neck_bottom, static_cast<float>(k - 1) / (kNeckRings - 1));
    for (float ph : phi) {
      Vec3 p = castRay({0, y, -0.15f}, {std::sin(ph), 0, std::cos(ph)});
      // The last ring closes in onto the Neck mesh, so the two meet without a step.
      if (k == kNeckRings) p = Vec3{0, y, -0.15f} + normalize(Vec3{p.x, 0, p.z + 0.15f}) * 0.356f;
      m.points.push_back(p);
    }
  }
  lay.rows = static_cast<int>(theta.size()) + kNeckRings;
  // Eye sockets, pressed back along -Z over the front of the face.
  const float eye_z = eyeCentreZ(kEyeX);
  for (Vec3& p : m.points)
    if (p.z > 0.3f) p.z = socketDepth(p, eye_z);
  m.side.assign(m.points.size(), 0);
  auto at = [&](int r, int c) { return 1 + r * cols + ((c % cols) + cols) % cols; };
  // The mouth slit: the mouth row's points between the corners get a second, lower copy.
  for (int c = 0; c < cols; ++c) {
    const Vec3& p = m.points[static_cast<std::size_t>(at(lay.mouth_row, c))];
    if (p.z > 0 && std::fabs(p.x) < kMouthHalfWidth - 0.004f) {
      lay.slit_cols.push_back(c);
      lay.slit_lower.push_back(static_cast<int>(m.points.size()));
      m.points.push_back(p);
      m.side.push_back(-1);
      m.side[static_cast<std::size_t>(at(lay.mouth_row, c))] = 1;
    }
  }
  auto lowerOf = [&](int r, int c) {
    if (r == lay.mouth_row)
      for (std::size_t k = 0; k < lay.slit_cols.size(); ++k)
        if (lay.slit_cols[k] == ((c % cols) + cols) % cols) return lay.slit_lower[k];
    return at(r, c);
  };
  for (int c = 0; c < cols; ++c) m.faces.push_back({0, at(0, c + 1), at(0, c)});
  for (int r = 0; r + 1 < lay.rows; ++r)
    for (int c = 0; c < cols; ++c) {
      // Faces below the mouth row use the slit's lower points.
      auto top = [&](int cc) { return r == lay.mouth_row ? lowerOf(r, cc) : at(r, cc); };
      m.faces.push_back({top(c), top(c + 1), at(r + 1, c + 1), at(r + 1, c)});
    }
  orientOutward(m, kRayOrigin);
  m.palette.reserve(m.points.size());
  for (const Vec3& p : m.points) m.palette.push_back(skinColor(p));
  return m;
}

// The mouth line (the slit) as a polyline from the right corner (-X) to the left one (+X).
std::vector<Vec3> mouthLine(const Mesh& skin, const SkinLayout& lay) {
  std::vector<Vec3> pts;
  auto at = [&](int c) {
    return skin.points[static_cast<std::size_t>(1 + lay.mouth_row * lay.cols + ((c % lay.cols) + lay.cols) % lay.cols)];
  };
  // Slit columns are contiguous around phi = 0; add the shared corner points at both ends.
  int first = lay.slit_cols.front(), last = lay.slit_cols.back();
  // Columns run from phi = -pi upward, so smaller columns are at -X.
  pts.push_back(at(first - 1));
  for (int c : lay.slit_cols) pts.push_back(at(c));
  pts.push_back(at(last + 1));
  if (pts.front().x > pts.back().x) std::reverse(pts.begin(), pts.end());
  return pts;
}

// The mouth line's height and depth at x (linear along the polyline, clamped at the ends).
Vec3 mouthAt(const std::vector<Vec3>& line, float x) {
  if (x <= line.front().x) return line.front();
  for (std::size_t i = 0; i + 1 < line.size(); ++i)
    if (x <= line[i + 1].x) return mix(line[i], line[i + 1], (x - line[i].x) / (line[i + 1].x - line[i].x));
  return line.back();
}

// ---- Lips, teeth, mouth ----------------------------------------------------------------------

// A lip: a tube along the mouth line, tapering to points at the corners. upper: +1 or -1.
Mesh makeLip(const std::vector<Vec3>& line, int upper) {
  Mesh m;
  m.name = upper > 0 ? "UpperLip" : "LowerLip";
  m.material = "LipMaterial";
  m.crease = 1.6f;
  const int n_along = 26, n_round = 12;
  const float x0 = line.front().x, x1 = line.back().x;
  auto frame = [&](float x, Vec3& p, Vec3& fwd) {
    p = mouthAt(line, x);
    float dx = 0.01f;
    float zl = frontDepthOfField(x - dx, p.y), zr = frontDepthOfField(x + dx, p.y);
    float zu = frontDepthOfField(x, p.y + dx), zd = frontDepthOfField(x, p.y - dx);
    fwd = normalize(Vec3{-(zr - zl) / (2 * dx), -(zu - zd) / (2 * dx), 1});
  };
  Vec3 end_r, end_l, f;
  frame(x0, end_r, f);
  frame(x1, end_l, f);
  m.points.push_back(end_r);
  for (int i = 1; i < n_along; ++i) {
    float u = static_cast<float>(i) / n_along;  // 0..1 from the right corner
    float x = mix(x0, x1, u);
    float s = 2 * u - 1;  // -1..1
    float taper = std::pow(std::max(0.0f, 1 - s * s), 0.45f);
    // The upper lip's cupid's bow: fuller either side of the middle, a dip at the middle.
    float bow = upper > 0 ? 1 + 0.22f * (bump2(s, 0, 0.28f, 0, 0.18f, 1) + bump2(s, 0, -0.28f, 0, 0.18f, 1)) -
                                0.12f * bump2(s, 0, 0, 0, 0.1f, 1)
                          : 1.0f;
    float height = (upper > 0 ? 0.040f : 0.050f) * taper * bow;  // half height
    float depth = (upper > 0 ? 0.048f : 0.052f) * taper;         // half depth
    Vec3 p, fwd;
    frame(x, p, fwd);
    Vec3 up = normalize(Vec3{0, 1, 0} - fwd * fwd.y);
    Vec3 centre = p + up * (height * static_cast<float>(upper)) - fwd * (0.35f * depth);
    for (int k = 0; k < n_round; ++k) {
      float a = 2 * kPi * static_cast<float>(k) / n_round;
      m.points.push_back(centre + up * (height * std::cos(a)) + fwd * (depth * std::sin(a)));
    }
  }
  m.points.push_back(end_l);
  const int last = static_cast<int>(m.points.size()) - 1;
  for (int k = 0; k < n_round; ++k) m.faces.push_back({0, 1 + (k + 1) % n_round, 1 + k});
  gridFaces(m, 1, n_along - 1, n_round, true);
  const int base = 1 + (n_along - 2) * n_round;
  for (int k = 0; k < n_round; ++k) m.faces.push_back({last, base + k, base + (k + 1) % n_round});
  orientClosed(m);
  m.side.assign(m.points.size(), static_cast<std::int8_t>(upper));
  return m;
}

// A curved band of teeth just behind the lips.
Mesh makeTeeth(const std::vector<Vec3>& line, int upper) {
  Mesh m;
  m.name = upper > 0 ? "UpperTeeth" : "LowerTeeth";
  m.material = "TeethMaterial";
  m.crease = 0.6f;
  m.solid = false;
  const int n = 15;
  const Vec3 mid = mouthAt(line, 0);
  for (int i = 0; i < n; ++i) {
    float s = -1 + 2 * static_cast<float>(i) / (n - 1);
    float x = s * 0.17f;
    float z = mid.z - 0.075f - 0.20f * s * s;  // the dental arch curves back
    float top = upper > 0 ? mid.y + 0.03f : mid.y - 0.008f;
    float bot = upper > 0 ? mid.y + 0.008f : mid.y - 0.03f;
    m.points.push_back({x, top, z});
    m.points.push_back({x, bot, z});
  }
  for (int i = 0; i + 1 < n; ++i) m.faces.push_back({2 * i, 2 * i + 1, 2 * i + 3, 2 * i + 2});
  orientOutward(m, {0, mid.y, mid.z - 0.5f});
  m.side.assign(m.points.size(), static_cast<std::int8_t>(upper));
  return m;
}

// An ellipsoid as a latitude-longitude mesh (poles as single points).
Mesh makeEllipsoid(const std::string& name, const Vec3& c, const Vec3& r, int rings, int segs) {
  Mesh m;
  m.name = name;
  m.points.push_back(c + Vec3{0, r.y, 0});
  for (int j = 1; j < rings; ++j) {
    float th = kPi / 2 - kPi * static_cast<float>(j) / rings;
    for (int i = 0; i < segs; ++i) {
      float ph = 2 * kPi * static_cast<float>(i) / segs;
      m.points.push_back(
          c + Vec3{r.x * std::cos(th) * std::sin(ph), r.y * std::sin(th), r.z * std::cos(th) * std::cos(ph)});
    }
  }
  m.points.push_back(c - Vec3{0, r.y, 0});
  const int last = static_cast<int>(m.points.size()) - 1;
  // The pole fans run against the neighbouring ring's grid edges, so the winding is consistent.
  for (int i = 0; i < segs; ++i) m.faces.push_back({0, 1 + (i + 1) % segs, 1 + i});
  gridFaces(m, 1, rings - 1, segs, true);
  const int base = 1 + (rings - 2) * segs;
  for (int i = 0; i < segs; ++i) m.faces.push_back({last, base + i, base + (i + 1) % segs});
  orientClosed(m);
  m.side.assign(m.points.size(), 0);
  return m;
}

// ---- Eyes, lids, brows, ears -----------------------------------------------------------------

// An eyeball centred at the origin, its pole toward +Z: pupil, iris and white as face colours.
Mesh makeEyeball(const std::string& name) {
  Mesh m;
  m.name = name;
  m.material = "EyeMaterial";
  m.crease = 1.6f;
  m.palette = {{0.95f, 0.94f, 0.92f}, {0.30f, 0.46f, 0.62f}, {0.03f, 0.03f, 0.04f}};
  m.color_per_vertex = false;
  // Ring angles from the front pole: the pupil ends at 0.17 rad, the iris at 0.46 rad.
  const std::vector<float> rings = {0.09f, 0.17f, 0.27f, 0.37f, 0.46f, 0.62f, 0.85f, 1.1f, 1.4f, 1.75f, 2.15f, 2.6f};
  const int segs = 24;
  const float r = kEyeRadius;
  m.points.push_back({0, 0, r});
  for (float a : rings)
    for (int i = 0; i < segs; ++i) {
      float ph = 2 * kPi * static_cast<float>(i) / segs;
      m.points.push_back({r * std::sin(a) * std::cos(ph), r * std::sin(a) * std::sin(ph), r * std::cos(a)});
    }
  m.points.push_back({0, 0, -r});
  const int nr = static_cast<int>(rings.size());
  auto colorFor = [&](float a) { return a <= 0.171f ? 2 : a <= 0.461f ? 1 : 0; };
  for (int i = 0; i < segs; ++i) {
    m.faces.push_back({0, 1 + i, 1 + (i + 1) % segs});
    m.color_index.push_back(2);
  }
  for (int j = 0; j + 1 < nr; ++j)
    for (int i = 0; i < segs; ++i) {
      m.faces.push_back({1 + j * segs + i, 1 + (j + 1) * segs + i, 1 + (j + 1) * segs + (i + 1) % segs,
                         1 + j * segs + (i + 1) % segs});
      m.color_index.push_back(colorFor(rings[static_cast<std::size_t>(j + 1)]));
    }
  const int last = static_cast<int>(m.points.size()) - 1, base = 1 + (nr - 1) * segs;
  for (int i = 0; i < segs; ++i) {
    m.faces.push_back({last, base + (i + 1) % segs, base + i});
    m.color_index.push_back(0);
  }
  orientClosed(m);
  m.side.assign(m.points.size(), 0);
  return m;
}

// The lid margin's latitude on the lid sphere at longitude lam (0 straight ahead): the upper lid
// at kUpperMargin, the lower at kLowerMargin, both meeting at the eye's corners (|lam| = kCorner).
constexpr float kCorner = 1.15f;        // radians
constexpr float kUpperMargin = 0.22f;   // radians above the eye's centre
constexpr float kLowerMargin = -0.37f;  // radians
constexpr float kLidTop = 1.38f;        // radians: the lids reach this far round the eye
constexpr float kLidSide = 1.50f;       // radians either side
float marginShape(float lam) {
  float t = std::fabs(lam) / kCorner;
  return t >= 1 ? 0.0f : std::pow(std::cos(t * kPi / 2), 0.8f);
}

// A lid: part of a sphere round the eye centre, from its margin (rolled in to touch the eyeball)
// to its far edge, which lies behind the skin.
Mesh makeLid(const std::string& name, const Vec3& eye, int upper) {
  Mesh m;
  m.name = name;
  m.material = "SkinMaterial";
  m.crease = 1.0f;
  const int n_lam = 22, n_rows = 9;
  for (int j = 0; j < n_rows; ++j)
    for (int i = 0; i <= n_lam; ++i) {
      float lam = -kLidSide + 2 * kLidSide * static_cast<float>(i) / n_lam;
      float margin = (upper > 0 ? kUpperMargin : kLowerMargin) * marginShape(lam);
      float far_edge = upper > 0 ? kLidTop : -kLidTop;
      // Row 0: the margin's inner edge against the eyeball; rows 1..: the lid's outer surface.
      float u = j == 0 ? 0.0f : static_cast<float>(j - 1) / (n_rows - 2);
      float th = mix(margin, far_edge, u * u * 0.85f + u * 0.15f);
      float r = j == 0 ? kEyeRadius * 1.015f : kLidRadius;
      if (j == 1) th += (upper > 0 ? 1.0f : -1.0f) * 0.02f;
      m.points.push_back(eye +
                         Vec3{r * std::cos(th) * std::sin(lam), r * std::sin(th), r * std::cos(th) * std::cos(lam)});
    }
  gridFaces(m, 0, n_rows, n_lam + 1, false);
  orientOutward(m, eye);
  m.side.assign(m.points.size(), 0);
  return m;
}

// An eyebrow: a flattened tube lying on the brow, thick at the inner end, thin at the outer end.
// side: +1 left (+X), -1 right.
Mesh makeBrow(const std::string& name, float side, Vec3& pivot) {
  Mesh m;
  m.name = name;
  m.material = "BrowMaterial";
  m.crease = 1.3f;
  const int n_along = 14, n_round = 8;
  std::vector<Vec3> spine;
  for (int i = 0; i < n_along; ++i) {
    float u = static_cast<float>(i) / (n_along - 1);  // 0 inner, 1 outer
    float x = side * mix(0.10f, 0.50f, u);
    float y = kBrowY + 0.045f * std::sin(kPi * std::min(1.0f, u * 1.15f)) - 0.035f * u * u;
    float z = frontDepthOfField(x, y) + 0.006f;
    spine.push_back({x, y, z});
  }
  pivot = spine.back();
  for (int i = 0; i < n_along; ++i) {
    float u = static_cast<float>(i) / (n_along - 1);
    float half_h = mix(0.030f, 0.012f, u) * (i == 0 ? 0.6f : 1.0f);
    float half_d = mix(0.014f, 0.007f, u);
    Vec3 p = spine[static_cast<std::size_t>(i)];
    // The brow's local normal: away from the head's centre, mostly forward.
    Vec3 n = normalize(Vec3{p.x * 0.6f, 0.1f, 1});
    Vec3 up = normalize(Vec3{0, 1, 0} - n * n.y);
    for (int k = 0; k < n_round; ++k) {
      float a = 2 * kPi * static_cast<float>(k) / n_round;
      m.points.push_back(p + up * (half_h * std::cos(a)) + n * (half_d * std::sin(a)));
    }
  }
  gridFaces(m, 0, n_along, n_round, true);
  // Close both ends with a polygon, wound against the rings' own edges.
  std::vector<std::int32_t> a_end, b_end;
  for (int k = 0; k < n_round; ++k) {
    a_end.push_back(n_round - 1 - k);
    b_end.push_back((n_along - 1) * n_round + k);
  }
  m.faces.push_back(a_end);
  m.faces.push_back(b_end);
  orientClosed(m);
  m.side.assign(m.points.size(), 0);
  return m;
}

// An ear: a cupped plate on the side of the head with a rolled rim. side: +1 left, -1 right.
Mesh makeEar(const std::string& name, float side) {
  Mesh m;
  m.name = name;
  m.material = "SkinMaterial";
  m.crease = 1.4f;
  m.solid = false;
  const int n_r = 6, n_a = 18;
  const Vec3 centre{side * 0.70f, 0.02f, -0.15f};
  // The ear's plane leans back 20 degrees from the head's side; u runs back, v up.
  const float lean = 20 * kDeg;
  const Vec3 out_dir = normalize(Vec3{side * std::cos(lean), 0, -std::sin(lean)});
  const Vec3 back_dir = normalize(Vec3{side * std::sin(lean), 0, -std::cos(lean)});
  const Vec3 up{0, 1, 0};
  m.points.push_back(centre + out_dir * 0.015f);
  for (int j = 1; j <= n_r; ++j) {
    float rho = static_cast<float>(j) / n_r;
    for (int i = 0; i < n_a; ++i) {
      float a = 2 * kPi * static_cast<float>(i) / n_a;
      float ca = std::cos(a), sa = std::sin(a);
      // Wider at the top than at the lobe; the front edge joins the head.
      float ru = 0.10f * (1 + 0.15f * sa), rv = 0.20f;
      float lift = 0.07f * rho * rho * (0.55f + 0.45f * ca);  // the back rim stands off the head
      if (j == n_r) lift -= 0.018f;                           // the rim rolls back in
      float rr = j == n_r ? rho * 0.96f : rho;
      m.points.push_back(centre + back_dir * (ru * rr * ca + 0.02f) + up * (rv * rr * sa) + out_dir * (0.015f + lift));
    }
  }
  for (int i = 0; i < n_a; ++i) m.faces.push_back({0, 1 + (i + 1) % n_a, 1 + i});
  gridFaces(m, 1, n_r, n_a, true);
  orientOutward(m, centre - out_dir * 0.3f);
  m.side.assign(m.points.size(), 0);
  // The skin tone as per-vertex colours (the same as SkinMaterial's diffuse colour, so the ear
  // looks as before), so that a blush can redden the ear.
  m.palette.assign(m.points.size(), Vec3{0.87f, 0.66f, 0.54f});
  return m;
}

// The neck below the head: an open tube, its top hidden inside the head's own neck.
Mesh makeNeck() {
  Mesh m;
  m.name = "Neck";
  m.material = "SkinMaterial";
  m.crease = 1.6f;
  const int rings = 8, segs = 32;
  for (int j = 0; j < rings; ++j) {
    float y = mix(-0.95f, -1.65f, static_cast<float>(j) / (rings - 1));
    float r = 0.352f + 0.04f * smoothstep(-1.45f, -1.65f, y);  // widening toward the shoulders
    for (int i = 0; i < segs; ++i) {
      float a = 2 * kPi * static_cast<float>(i) / segs;
      m.points.push_back({r * std::sin(a), y, -0.15f + r * std::cos(a)});
    }
  }
  gridFaces(m, 0, rings, segs, true);
  orientOutward(m, {0, -1.4f, -0.15f});
  m.side.assign(m.points.size(), 0);
  m.palette.reserve(m.points.size());
  for (const Vec3& p : m.points) m.palette.push_back(skinColor(p));
  return m;
}

Face makeCanonical(SkinLayout& lay, std::vector<Vec3>& mouth) {
  Face f;
  Mesh skin = makeSkin(lay);
  mouth = mouthLine(skin, lay);
  f.meshes.push_back(std::move(skin));
  f.meshes.push_back(makeLip(mouth, 1));
  f.meshes.push_back(makeLip(mouth, -1));
  f.meshes.push_back(makeTeeth(mouth, 1));
  f.meshes.push_back(makeTeeth(mouth, -1));
  Vec3 mid = mouthAt(mouth, 0);
  Mesh cavity = makeEllipsoid("MouthCavity", {0, mid.y - 0.10f, mid.z - 0.30f}, {0.20f, 0.20f, 0.20f}, 10, 18);
  cavity.material = "MouthMaterial";
  f.meshes.push_back(std::move(cavity));
  f.meshes.push_back(makeEar("LeftEar", 1));
  f.meshes.push_back(makeEar("RightEar", -1));
  const float ez = eyeCentreZ(kEyeX);
  f.left_eye_pos = {kEyeX, kEyeY, ez};
  f.right_eye_pos = {-kEyeX, kEyeY, ez};
  f.meshes.push_back(makeEyeball("LeftEyeball"));
  f.meshes.push_back(makeEyeball("RightEyeball"));
  f.meshes.push_back(makeLid("LeftUpperLid", f.left_eye_pos, 1));
  f.meshes.push_back(makeLid("LeftLowerLid", f.left_eye_pos, -1));
  f.meshes.push_back(makeLid("RightUpperLid", f.right_eye_pos, 1));
  f.meshes.push_back(makeLid("RightLowerLid", f.right_eye_pos, -1));
  f.meshes.push_back(makeBrow("LeftBrowHair", 1, f.left_brow_pivot));
  f.meshes.push_back(makeBrow("RightBrowHair", -1, f.right_brow_pivot));
  f.meshes.push_back(makeNeck());
  return f;
}

// ---------------------------------------------------------------------------------------------
// Expressions: each changes positions through a smooth field, or a Transform's rotation.

struct MouthFrame {
  std::vector<Vec3> line;
  float mouthY(float x) const { return mouthAt(line, x).y; }
};

// How much a point goes with the lower jaw: 0 above the mouth, 1 below, split sharply at the slit
// (upper points 0, lower points 1 in the middle of the mouth, both 1/2 at the corners) and
// blended smoothly beyond the corners and away from the mouth.
float jawShare(const MouthFrame& mf, const Vec3& p, int side) {
  const float w = kMouthHalfWidth;
  float g = smoothstep(w, w - 0.07f, std::fabs(p.x));  // 1 inside the mouth, 0 at the corners
  if (side > 0) return 0.5f * (1 - g);
  if (side < 0) return 0.5f * (1 + g);
  float y_rel = p.y - mf.mouthY(p.x);
  float beyond = std::max(0.0f, std::fabs(p.x) - (w - 0.07f));
  float t = std::min(0.30f, 0.012f + 1.1f * beyond);
  return smoothstep(t, -t, y_rel);
}

// The region the jaw carries: the lower face and chin, not the back of the head or the neck.
float jawRegion(const Vec3& p) {
  return smoothstep(-0.25f, 0.25f, p.z) * smoothstep(-1.35f, -0.95f, p.y);
}

const Vec3 kJawPivot{0, -0.08f, -0.18f};

// The lower teeth are carried whole (share 1); everything else by its share of the jaw.
Vec3 jawOpen(const MouthFrame& mf, const Vec3& p, int side, float angle, bool whole = false) {
  float s = whole ? 1.0f : jawShare(mf, p, side) * jawRegion(p);
  return rotateAbout(p, kJawPivot, {1, 0, 0}, angle * s);
}

using Field = std::function<Vec3(const Vec3& p, int side, const std::string& mesh)>;

void applyField(Face& f, const std::vector<std::string>& meshes, const Field& field) {
  for (const std::string& name : meshes) {
    Mesh& m = f.meshes[static_cast<std::size_t>(meshIndex(f, name))];
    for (std::size_t i = 0; i < m.points.size(); ++i) {
      Vec3 q = field(m.points[i], m.side[i], name);
      // Offsets below a ten-millionth of a unit are no motion (the fields' far tails).
      if (length(q - m.points[i]) > 1e-7f) m.points[i] = q;
    }
  }
}

const std::vector<std::string> kMouthMeshes = {"Skin", "UpperLip", "LowerLip"};

// Eyelids: the margin moves along the lid sphere to latitude `target(lam)`, the far edge stays,
// and the points between follow in proportion (all on the sphere at weight 1).
void moveLid(Face& f, const std::string& name, const Vec3& eye, int upper, float delta_at_centre) {
  Mesh& m = f.meshes[static_cast<std::size_t>(meshIndex(f, name))];
  const float far_edge = upper > 0 ? kLidTop : -kLidTop;
  for (Vec3& p : m.points) {
    Vec3 q = p - eye;
    float r = length(q);
    float th = std::asin(std::clamp(q.y / r, -1.0f, 1.0f));
    float lam = std::atan2(q.x, q.z);
    float margin = (upper > 0 ? kUpperMargin : kLowerMargin) * marginShape(lam);
    float share = clamp01((far_edge - th) / (far_edge - margin));
    float nth = th + delta_at_centre * marginShape(lam) * share;
    p = eye + Vec3{r * std::cos(nth) * std::sin(lam), r * std::sin(nth), r * std::cos(nth) * std::cos(lam)};
  }
}

// Vascular expressions (the colour changes the paper's conclusion names, after Kalra and
// Magnenat-Thalmann 1994): blood comes into or leaves a region of the skin, so its colour moves
// toward a target by a share that follows the region's anatomy. Hair does not change colour.
// Shares below 1% are left alone (the regions' far tails), so an expression changes only its
// region's colours.
using Share = std::function<float(const Vec3& p, const std::string& mesh)>;

void recolour(Face& f, const std::vector<std::string>& meshes, const Share& share, const Vec3& target) {
  for (const std::string& name : meshes) {
    Mesh& m = f.meshes[static_cast<std::size_t>(meshIndex(f, name))];
    for (std::size_t i = 0; i < m.palette.size(); ++i) {
      float t = clamp01(share(m.points[i], name));
      if (name == "Skin") t *= 1 - hairShare(m.points[i]);
      if (t > 0.01f) m.palette[i] = mix(m.palette[i], target, t);
    }
  }
}

// The regions. Unit of the sizes: scene units (1 is about 11 cm).
// The malar (cheek) region below and outside the eyes, where a blush shows first.
float cheekShare(const Vec3& p) {
  return (bump2(p.x, p.y, 0.38f, -0.20f, 0.15f, 0.13f) + bump2(p.x, p.y, -0.38f, -0.20f, 0.15f, 0.13f)) *
         smoothstep(0.25f, 0.5f, p.z);
}
// The tip and wings of the nose (the nose's front, z beyond 0.7).
float noseShare(const Vec3& p) {
  return bump2(p.x, p.y, 0, -0.17f, 0.085f, 0.085f) * smoothstep(0.68f, 0.80f, p.z);
}
// The forehead, between the brows and the hairline.
float foreheadShare(const Vec3& p) {
  return bump2(p.x, p.y, 0, 0.45f, 0.40f, 0.22f) * smoothstep(0.2f, 0.5f, p.z);
}
// The front of the face (not the back of the head).
float frontShare(const Vec3& p) {
  return smoothstep(0.0f, 0.45f, p.z);
}
// The throat and the sides of the neck, below the jaw.
float neckShare(const Vec3& p) {
  return smoothstep(-0.72f, -0.95f, p.y);
}

struct ExpressionDef {
  const char* name;
  std::function<void(Face&, const MouthFrame&)> apply;
};

std::vector<ExpressionDef> expressions() {
  std::vector<ExpressionDef> e;
  // Eyes: rigid rotations of both eye Transforms (about each eye's centre).
  e.push_back({"eyes_up", [](Face& f, const MouthFrame&) {
                 f.left_eye = f.right_eye = Quat::fromAxisAngle(1, 0, 0, -20 * kDeg);  // +Z toward +Y
               }});
  e.push_back({"eyes_left", [](Face& f, const MouthFrame&) {
                 f.left_eye = f.right_eye = Quat::fromAxisAngle(0, 1, 0, 25 * kDeg);  // +Z toward +X
               }});
  // Eyebrows: rigid rotations about the brow's outer end; positive raises the inner end.
  e.push_back(
      {"eyebrow_left", [](Face& f, const MouthFrame&) { f.left_brow = Quat::fromAxisAngle(0, 0, 1, -14 * kDeg); }});
  e.push_back(
      {"eyebrow_right", [](Face& f, const MouthFrame&) { f.right_brow = Quat::fromAxisAngle(0, 0, 1, 14 * kDeg); }});
  // Blinks: the upper lid's margin comes down to just above the lower lid's.
  const float close = kLowerMargin - kUpperMargin + 0.05f;
  e.push_back(
      {"blink_left", [close](Face& f, const MouthFrame&) { moveLid(f, "LeftUpperLid", f.left_eye_pos, 1, close); }});
  e.push_back(
      {"blink_right", [close](Face& f, const MouthFrame&) { moveLid(f, "RightUpperLid", f.right_eye_pos, 1, close); }});
  // Lower lids rise a third of the way.
  const float rise = 0.26f;
  e.push_back(
      {"lower_lid_left", [rise](Face& f, const MouthFrame&) { moveLid(f, "LeftLowerLid", f.left_eye_pos, -1, rise); }});
  e.push_back({"lower_lid_right",
               [rise](Face& f, const MouthFrame&) { moveLid(f, "RightLowerLid", f.right_eye_pos, -1, rise); }});
  // Sneers: the nostril's wing and the upper lip on that side go up.
  for (float s : {1.0f, -1.0f}) {
    e.push_back({s > 0 ? "sneer_left" : "sneer_right", [s](Face& f, const MouthFrame& mf) {
                   applyField(f, kMouthMeshes, [&mf, s](const Vec3& p, int side, const std::string&) {
                     float front = smoothstep(0.3f, 0.6f, p.z);
                     float wing = bump2(p.x, p.y, s * 0.10f, -0.22f, 0.075f, 0.075f) * front;
                     float lip = bump2(p.x, p.y, s * 0.09f, mf.mouthY(p.x) + 0.05f, 0.10f, 0.09f) * front *
                                 (1 - jawShare(mf, p, side));
                     return p + Vec3{s * 0.010f, 0.050f, 0.014f} * wing + Vec3{s * 0.006f, 0.045f, 0.010f} * lip;
                   });
                 }});
  }
  // Smiles: the mouth's corner goes up, out and back; the cheek rises and bunches forward.
  for (float s : {1.0f, -1.0f}) {
    e.push_back({s > 0 ? "smile_left" : "smile_right", [s](Face& f, const MouthFrame& mf) {
                   const Vec3 corner = mouthAt(mf.line, s * kMouthHalfWidth);
                   applyField(f, kMouthMeshes, [corner, s](const Vec3& p, int, const std::string&) {
                     float c = bump3(p, corner, {0.15f, 0.13f, 0.2f});
                     float cheek = bump3(p, {s * 0.34f, -0.25f, 0.66f}, {0.15f, 0.13f, 0.2f});
                     return p + Vec3{s * 0.045f, 0.060f, -0.022f} * c + Vec3{s * 0.006f, 0.030f, 0.018f} * cheek;
                   });
                 }});
  }
  // "Ahh": the jaw drops 16 degrees about the jaw joint; the lower lip and teeth go with it.
  e.push_back({"mouth_ahh", [](Face& f, const MouthFrame& mf) {
                 applyField(f, {"Skin", "UpperLip", "LowerLip", "LowerTeeth"},
                            [&mf](const Vec3& p, int side, const std::string& mesh) {
                              return jawOpen(mf, p, side, 16 * kDeg, mesh == "LowerTeeth");
                            });
               }});
  // "Ohh": lips rounded and pushed forward, the corners drawn in, the mouth a little open.
  e.push_back({"mouth_ohh", [](Face& f, const MouthFrame& mf) {
                 const Vec3 mid = mouthAt(mf.line, 0);
                 applyField(f, {"Skin", "UpperLip", "LowerLip", "LowerTeeth"},
                            [&mf, mid](const Vec3& p, int side, const std::string& mesh) {
                              Vec3 q = p;
                              float k = bump3(p, mid, {0.30f, 0.22f, 0.3f}) * smoothstep(0.2f, 0.5f, p.z);
                              if (mesh != "LowerTeeth") {
                                q.x -= p.x * 0.45f * k;  // corners drawn in
                                q.z += 0.085f * k;       // pushed forward
                                // The opening: the lips part in the middle, not at the corners.
                                float open = std::max(0.0f, 1 - sq(p.x / kMouthHalfWidth));
                                float j = jawShare(mf, p, side);
                                float near_mouth = std::exp(-sq((p.y - mf.mouthY(p.x)) / 0.09f));
                                q.y += (0.018f * (1 - j) - 0.030f * j) * open * near_mouth;
                              }
                              return jawOpen(mf, q, side, 5 * kDeg, mesh == "LowerTeeth");
                            });
               }});
  // Head rotations: the Head Transform turns 30 degrees about the neck.
  e.push_back({"head_rot_z", [](Face& f, const MouthFrame&) { f.head = Quat::fromAxisAngle(0, 0, 1, 30 * kDeg); }});
  e.push_back({"head_rot_y", [](Face& f, const MouthFrame&) { f.head = Quat::fromAxisAngle(0, 1, 0, 30 * kDeg); }});
  e.push_back({"head_rot_x", [](Face& f, const MouthFrame&) { f.head = Quat::fromAxisAngle(1, 0, 0, 30 * kDeg); }});
  // Vascular expressions (colours only; no point moves).
  // Blush (shyness, embarrassment): the cheeks, the tip and wings of the nose, and the ears redden.
  e.push_back({"blush", [](Face& f, const MouthFrame&) {
                 const Vec3 red{0.93f, 0.42f, 0.40f};
                 recolour(f, {"Skin"}, [](const Vec3& p, const std::string&) { return 0.65f * cheekShare(p) + 0.55f * noseShare(p); },
                          red);
                 recolour(f, {"LeftEar", "RightEar"}, [](const Vec3&, const std::string&) { return 0.5f; }, red);
               }});
  // Flush (anger, exertion): the forehead and the neck redden most, the whole face a little.
  e.push_back({"flush", [](Face& f, const MouthFrame&) {
                 const Vec3 red{0.92f, 0.40f, 0.34f};
                 recolour(f, {"Skin", "Neck"}, [](const Vec3& p, const std::string& mesh) {
                   if (mesh == "Neck") return 0.5f;
                   return 0.25f * frontShare(p) + 0.40f * foreheadShare(p) + 0.45f * neckShare(p);
                 }, red);
                 recolour(f, {"LeftEar", "RightEar"}, [](const Vec3&, const std::string&) { return 0.3f; }, red);
               }});
  // Pale (fear, shock): blood leaves the cheeks and lips; the cheeks lose their colour toward an
  // ashen tone, the face a little, and the lips turn a greyish pink.
  e.push_back({"pale", [](Face& f, const MouthFrame&) {
                 const Vec3 ashen{0.86f, 0.80f, 0.74f};
                 recolour(f, {"Skin"}, [](const Vec3& p, const std::string&) { return 0.55f * cheekShare(p) + 0.25f * frontShare(p); },
                          ashen);
                 f.lip_color = {0.66f, 0.50f, 0.50f};
               }});
  return e;
}

// ---------------------------------------------------------------------------------------------
// The scene, built with the scene API and written by the canonical writer.

// Coordinates rounded to 1e-5 units, so the files are short and the same numbers every time.
float round5(float v) {
  return static_cast<float>(std::round(static_cast<double>(v) * 1e5) / 1e5);
}

class SceneBuilder {
 public:
  Node* node(const char* type, const std::string& def = "") {
    Node* n = scene_->newNode(builtinNodeType(type));
    n->def_name = def;
    return n;
  }
  static void setFloats(Node* n, const char* field, FieldType t, std::vector<float> v) {
    n->set(field, FieldValue::ofFloats(t, std::move(v)));
  }
  static void setNodes(Node* n, const char* field, std::vector<Node*> v) {
    n->set(field, FieldValue::ofNodes(n->decl(static_cast<std::uint32_t>(n->findField(field))).type, std::move(v)));
  }
  void root(Node* n) {
    Statement s;
    s.kind = Statement::Kind::kNode;
    s.node = n;
    scene_->root.statements.push_back(s);
  }
  std::unique_ptr<Scene> take() { return std::move(scene_); }

 private:
  std::unique_ptr<Scene> scene_ = std::make_unique<Scene>();
};

std::vector<float> rotationField(const Quat& q) {
  double x, y, z, a;
  q.toAxisAngle(x, y, z, a);
  return {round5(static_cast<float>(x)), round5(static_cast<float>(y)), round5(static_cast<float>(z)),
          round5(static_cast<float>(a))};
}
std::vector<float> vec3Field(const Vec3& v) {
  return {round5(v.x), round5(v.y), round5(v.z)};
}

std::unique_ptr<Scene> buildScene(const Face& f) {
  SceneBuilder b;
  auto material = [&](const std::string& def, Vec3 diffuse, Vec3 specular, float shininess, float ambient) {
    Node* m = b.node("Material", def);
    SceneBuilder::setFloats(m, "diffuseColor", FieldType::SFColor, vec3Field(diffuse));
    SceneBuilder::setFloats(m, "specularColor", FieldType::SFColor, vec3Field(specular));
    SceneBuilder::setFloats(m, "shininess", FieldType::SFFloat, {shininess});
    SceneBuilder::setFloats(m, "ambientIntensity", FieldType::SFFloat, {ambient});
    return m;
  };
  Node* skin_mat = material("SkinMaterial", {0.87f, 0.66f, 0.54f}, {0.12f, 0.10f, 0.09f}, 0.12f, 0.35f);
  Node* lip_mat = material("LipMaterial", f.lip_color, {0.25f, 0.18f, 0.18f}, 0.25f, 0.3f);
  Node* eye_mat = material("EyeMaterial", {0.95f, 0.94f, 0.92f}, {0.7f, 0.7f, 0.7f}, 0.85f, 0.3f);
  Node* brow_mat = material("BrowMaterial", {0.20f, 0.13f, 0.08f}, {0.05f, 0.05f, 0.05f}, 0.1f, 0.3f);
  Node* teeth_mat = material("TeethMaterial", {0.93f, 0.91f, 0.84f}, {0.3f, 0.3f, 0.3f}, 0.4f, 0.3f);
  Node* mouth_mat = material("MouthMaterial", {0.28f, 0.07f, 0.07f}, {0, 0, 0}, 0.1f, 0.2f);
  std::vector<std::pair<std::string, Node*>> materials = {{"SkinMaterial", skin_mat},   {"LipMaterial", lip_mat},
                                                          {"EyeMaterial", eye_mat},     {"BrowMaterial", brow_mat},
                                                          {"TeethMaterial", teeth_mat}, {"MouthMaterial", mouth_mat}};
  auto shape = [&](const Mesh& m) {
    Node* s = b.node("Shape", m.name);
    Node* app = b.node("Appearance");
    for (const auto& [name, mat] : materials)
      if (name == m.material) SceneBuilder::setNodes(app, "material", {mat});
    SceneBuilder::setNodes(s, "appearance", {app});
    Node* ifs = b.node("IndexedFaceSet");
    Node* coord = b.node("Coordinate", m.name + "Coord");
    std::vector<float> pts;
    for (const Vec3& p : m.points) {
      pts.push_back(round5(p.x));
      pts.push_back(round5(p.y));
      pts.push_back(round5(p.z));
    }
    SceneBuilder::setFloats(coord, "point", FieldType::MFVec3f, std::move(pts));
    SceneBuilder::setNodes(ifs, "coord", {coord});
    std::vector<std::int32_t> idx;
    for (const auto& fc : m.faces) {
      idx.insert(idx.end(), fc.begin(), fc.end());
      idx.push_back(-1);
    }
    ifs->set("coordIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(idx)));
    if (!m.palette.empty()) {
      Node* color = b.node("Color", m.name + "Colors");
      std::vector<float> cs;
      for (const Vec3& c : m.palette) {
        cs.push_back(std::round(c.x * 1000) / 1000);
        cs.push_back(std::round(c.y * 1000) / 1000);
        cs.push_back(std::round(c.z * 1000) / 1000);
      }
      SceneBuilder::setFloats(color, "color", FieldType::MFColor, std::move(cs));
      SceneBuilder::setNodes(ifs, "color", {color});
      if (!m.color_per_vertex) {
        ifs->set("colorPerVertex", FieldValue::ofBool(false));
        ifs->set("colorIndex", FieldValue::ofInts(FieldType::MFInt32, m.color_index));
      }
    }
    ifs->set("solid", FieldValue::ofBool(m.solid));
    SceneBuilder::setFloats(ifs, "creaseAngle", FieldType::SFFloat, {m.crease});
    SceneBuilder::setNodes(s, "geometry", {ifs});
    return s;
  };
  auto transform = [&](const std::string& def, const Vec3& translation, const Vec3& centre, const Quat& rot,
                       std::vector<Node*> children) {
    Node* t = b.node("Transform", def);
    SceneBuilder::setFloats(t, "translation", FieldType::SFVec3f, vec3Field(translation));
    SceneBuilder::setFloats(t, "center", FieldType::SFVec3f, vec3Field(centre));
    SceneBuilder::setFloats(t, "rotation", FieldType::SFRotation, rotationField(rot));
    SceneBuilder::setNodes(t, "children", std::move(children));
    return t;
  };
  auto meshNode = [&](const std::string& name) {
    return shape(f.meshes[static_cast<std::size_t>(meshIndex(f, name))]);
  };

  Node* info = b.node("WorldInfo");
  info->set("title", FieldValue::ofStrings(FieldType::SFString, {"InterFace sample head"}));
  info->set("info", FieldValue::ofStrings(
                        FieldType::MFString,
                        {"Generated by samples/head/make_head (docs/sample-head.md).",
                         "+Y up, the face looks down +Z, +X is the character's left; 1 unit is about 11 cm."}));
  b.root(info);
  Node* vp = b.node("Viewpoint", "FrontView");
  SceneBuilder::setFloats(vp, "position", FieldType::SFVec3f, {0, -0.05f, 7.0f});
  SceneBuilder::setFloats(vp, "fieldOfView", FieldType::SFFloat, {0.40f});
  vp->set("description", FieldValue::ofStrings(FieldType::SFString, {"Front"}));
  b.root(vp);

  std::vector<Node*> head_children;
  for (const char* n :
       {"Skin", "UpperLip", "LowerLip", "UpperTeeth", "LowerTeeth", "MouthCavity", "LeftEar", "RightEar"})
    head_children.push_back(meshNode(n));
  head_children.push_back(transform("LeftEye", f.left_eye_pos, {0, 0, 0}, f.left_eye, {meshNode("LeftEyeball")}));
  head_children.push_back(transform("RightEye", f.right_eye_pos, {0, 0, 0}, f.right_eye, {meshNode("RightEyeball")}));
  for (const char* n : {"LeftUpperLid", "LeftLowerLid", "RightUpperLid", "RightLowerLid"})
    head_children.push_back(meshNode(n));
  head_children.push_back(transform("LeftBrow", {0, 0, 0}, f.left_brow_pivot, f.left_brow, {meshNode("LeftBrowHair")}));
  head_children.push_back(
      transform("RightBrow", {0, 0, 0}, f.right_brow_pivot, f.right_brow, {meshNode("RightBrowHair")}));
  b.root(meshNode("Neck"));
  b.root(transform("Head", {0, 0, 0}, f.neck_pivot, f.head, std::move(head_children)));
  return b.take();
}

// The BLE order of the paper (section 3), then the vascular expressions.
const char* const kOrder[] = {"eyes_up",     "eyes_left",      "eyebrow_left",    "eyebrow_right", "blink_left",
                              "blink_right", "lower_lid_left", "lower_lid_right", "sneer_left",    "sneer_right",
                              "smile_left",  "smile_right",    "mouth_ahh",       "mouth_ohh",     "head_rot_z",
                              "head_rot_y",  "head_rot_x",
                              // The sample head's vascular expressions (colour deltas), after the 17.
                              "blush", "flush", "pale"};

}  // namespace
}  // namespace iface

int main(int argc, char** argv) {
  using namespace iface;
  if (argc != 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::fprintf(
        argc == 2 ? stdout : stderr,
        "usage: make_head OUT_DIR\n\nWrites the InterFace sample head into OUT_DIR: canonical.wrl, the paper's\n"
        "17 expression files (NAME.wrl), the vascular expressions blush, flush and pale, and\n"
        "order.txt (docs/sample-head.md).\n");
    return argc == 2 ? 0 : 2;
  }
  const std::string dir = argv[1];
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "make_head: error: cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return 1;
  }
  SkinLayout lay;
  std::vector<Vec3> mouth;
  const Face canonical = makeCanonical(lay, mouth);
  MouthFrame mf{mouth};
  auto write = [&](const std::string& name, const Face& f) {
    if (Result<void> saved = writeFile(dir + "/" + name + ".wrl", writeVrml(*buildScene(f))); !saved) {
      std::fprintf(stderr, "make_head: error: %s\n", saved.error().c_str());
      std::exit(1);
    }
  };
  write("canonical", canonical);
  std::string order;
  std::vector<ExpressionDef> defs = expressions();
  for (const char* name : kOrder) {
    auto it =
        std::find_if(defs.begin(), defs.end(), [&](const ExpressionDef& d) { return std::string(d.name) == name; });
    Face f = canonical;
    it->apply(f, mf);
    write(name, f);
    order += std::string(name) + "\n";
  }
  if (Result<void> saved = writeFile(dir + "/order.txt", order); !saved) {
    std::fprintf(stderr, "make_head: error: %s\n", saved.error().c_str());
    return 1;
  }
  std::size_t total = 0;
  for (const Mesh& m : canonical.meshes) total += m.points.size();
  std::printf("make_head: wrote %s (canonical + %zu expressions, %zu points)\n", dir.c_str(), std::size(kOrder), total);
  return 0;
}
