// `iface refine` (rig/refine.h) on a low-poly head made here: refined counts predicted by hand from
// V, E and F, every expression's offsets against its own face and the canonical face subdivided
// independently, rigid changes and per-face colours carried through.
#include "iface/rig/refine.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "iface/rig/keys.h"
#include "iface/scene/field_values.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

constexpr float kPi = 3.14159265358979f;

// A 1990s-style head: an ellipsoid of kAround x (kRings - 1) + 2 = 314 points (triangle fans at
// the poles, quads between), with a band of red "lip" faces, in a DEF'd Transform.
constexpr int kAround = 24, kRings = 14;

struct Head {
  std::vector<Vec3> points;
  std::vector<std::vector<std::int32_t>> faces;
  std::vector<std::int32_t> face_color;  // 0 skin, 1 lips
};

Head makeHead() {
  Head h;
  h.points.push_back({0, 1.2f, 0});  // top pole
  for (int j = 1; j < kRings; ++j)
    for (int i = 0; i < kAround; ++i) {
      float th = kPi * j / kRings, ph = 2 * kPi * i / kAround;
      h.points.push_back({0.8f * std::sin(th) * std::sin(ph), 1.2f * std::cos(th), 0.9f * std::sin(th) * std::cos(ph)});
    }
  h.points.push_back({0, -1.2f, 0});  // bottom pole
  const std::int32_t bottom = static_cast<std::int32_t>(h.points.size() - 1);
  auto at = [](int j, int i) { return static_cast<std::int32_t>(1 + (j - 1) * kAround + (i + kAround) % kAround); };
  // Outward, counter-clockwise seen from outside (+Z is the face's front, at phi = 0).
  for (int i = 0; i < kAround; ++i) h.faces.push_back({0, at(1, i), at(1, i + 1)});
  for (int j = 1; j + 1 < kRings; ++j)
    for (int i = 0; i < kAround; ++i) h.faces.push_back({at(j, i), at(j + 1, i), at(j + 1, i + 1), at(j, i + 1)});
  for (int i = 0; i < kAround; ++i) h.faces.push_back({at(kRings - 1, i + 1), at(kRings - 1, i), bottom});
  for (const auto& f : h.faces) {
    // Lips: the five quads between rings 9 and 10 nearest the front (phi = 0).
    const bool band = f.size() == 4 && f[0] >= at(9, 0) && f[0] < at(10, 0);
    const int i = (f[0] - 1) % kAround;
    const bool lips = band && (i >= kAround - 3 || i <= 1);
    h.face_color.push_back(lips ? 1 : 0);
  }
  return h;
}

std::string faceText(const Head& h, const std::vector<Vec3>& pts, const std::string& rotation) {
  std::string o = "#VRML V2.0 utf8\nDEF Head Transform { rotation " + rotation +
                  " children [\n Shape { appearance Appearance { material Material {} }\n"
                  "  geometry DEF Skin IndexedFaceSet { creaseAngle 1.5 colorPerVertex FALSE\n"
                  "   color Color { color [ 0.9 0.7 0.6, 0.8 0.1 0.1 ] }\n   coord DEF SkinCoord Coordinate { point [\n";
  for (const Vec3& p : pts) o += "    " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + ",\n";
  o += "   ] }\n   coordIndex [";
  for (const auto& f : h.faces) {
    for (std::int32_t v : f) o += " " + std::to_string(v);
    o += " -1";
  }
  o += " ]\n   colorIndex [";
  for (std::int32_t c : h.face_color) o += " " + std::to_string(c);
  o += " ] } }\n DEF Eye Transform { translation 0.3 0.4 0.8 children Shape { geometry Sphere { radius 0.1 } } }\n] }\n";
  return o;
}

// The expressions: points moved by a rule (a smile lifts the mouth corners, the jaw drops the
// chin, a blink moves the upper lid region) and a nod (a rigid turn of the whole head).
struct Expr {
  std::string name;
  std::vector<Vec3> points;
  std::string rotation = "1 0 0 0";
};

std::vector<Expr> makeExpressions(const Head& h) {
  std::vector<Expr> out;
  auto moved = [&](auto rule) {
    std::vector<Vec3> p = h.points;
    for (Vec3& v : p) v += rule(v);
    return p;
  };
  out.push_back({"smile", moved([](Vec3 v) {
                   bool mouth = v.z > 0.5f && v.y < -0.1f && v.y > -0.6f && std::fabs(v.x) > 0.15f;
                   return mouth ? Vec3{0.05f * v.x, 0.12f, -0.03f} : Vec3{};
                 })});
  out.push_back({"jaw", moved([](Vec3 v) { return v.y < -0.4f && v.z > 0 ? Vec3{0, -0.15f * v.z, 0} : Vec3{}; })});
  out.push_back({"blink", moved([](Vec3 v) {
                   return v.z > 0.5f && v.y > 0.3f && v.y < 0.6f ? Vec3{0, -0.05f, 0.01f} : Vec3{};
                 })});
  out.push_back({"nod", h.points, "1 0 0 0.3"});
  return out;
}

struct Made {
  std::vector<test::Parsed> parsed;
  std::unique_ptr<FaceRig> rig;
};

Made makeRig(const Head& h, const std::vector<Expr>& exprs, DiagnosticSink& sink) {
  Made m;
  m.parsed.push_back(test::parse(faceText(h, h.points, "1 0 0 0"), {}, "canonical.wrl"));
  std::vector<std::string> names;
  std::vector<const Scene*> scenes;
  for (const Expr& e : exprs) {
    m.parsed.push_back(test::parse(faceText(h, e.points, e.rotation), {}, e.name + ".wrl"));
    names.push_back(e.name);
  }
  for (const auto& p : m.parsed) EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  for (std::size_t i = 1; i < m.parsed.size(); ++i) scenes.push_back(m.parsed[i].scene.get());
  m.rig = FaceRig::extract(*m.parsed[0].scene, names, scenes, ExtractOptions{}, sink);
  return m;
}

int meshIndex(const FaceRig& rig, const std::string& key) {
  for (std::size_t i = 0; i < rig.meshes().size(); ++i)
    if (rig.meshes()[i].key == key) return static_cast<int>(i);
  return -1;
}

// The points of mesh m in expression e at weight 1, from the rig's own deltas.
std::vector<Vec3> expressionPoints(const FaceRig& rig, std::size_t m, std::size_t e) {
  std::vector<Vec3> p = rig.meshes()[m].points;
  for (const MeshDelta& d : rig.expressions()[e].meshes)
    if (d.mesh == m)
      for (std::size_t k = 0; k < d.indices.size(); ++k) p[d.indices[k]] += d.offsets[k];
  return p;
}

std::vector<Vec3> subdivideAlone(const Head& h, const std::vector<Vec3>& pts, SubdivisionScheme s, int levels) {
  std::vector<std::int32_t> corners;
  std::vector<std::uint32_t> start{0};
  for (const auto& f : h.faces) {
    corners.insert(corners.end(), f.begin(), f.end());
    start.push_back(static_cast<std::uint32_t>(corners.size()));
  }
  Subdivision sub;
  Result<void> built = sub.build(corners, start, pts, true, s, levels);
  EXPECT_TRUE(built.ok()) << built.error();
  return sub.apply(pts);
}

class Refine : public ::testing::TestWithParam<SubdivisionScheme> {};

TEST_P(Refine, LowPolyHeadKeepsEveryExpression) {
  const SubdivisionScheme scheme = GetParam();
  Head h = makeHead();
  ASSERT_EQ(h.points.size(), 314u);
  std::vector<Expr> exprs = makeExpressions(h);
  DiagnosticSink sink;
  Made made = makeRig(h, exprs, sink);
  ASSERT_TRUE(made.rig) << sink.formatAll();
  // The head is closed, manifold and consistently wound: extraction's checks say nothing.
  EXPECT_EQ(sink.formatAll(), "");
  const FaceRig& rig = *made.rig;

  // V, E, F of the head, counted here from the faces.
  const std::size_t V = h.points.size(), F = h.faces.size();
  std::set<std::pair<std::int32_t, std::int32_t>> edges;
  std::size_t corners = 0, extra_diagonals = 0, triangles = 0;
  for (const auto& f : h.faces) {
    for (std::size_t k = 0; k < f.size(); ++k)
      edges.insert(std::minmax(f[k], f[(k + 1) % f.size()]));
    corners += f.size();
    extra_diagonals += f.size() - 3;  // Loop triangulates first: an n-gon gains n - 3 edges, n - 2 triangles
    triangles += f.size() - 2;
  }
  const std::size_t E = edges.size();
  EXPECT_EQ(V - E + F, 2u);  // a sphere (Euler)

  for (int levels : {1, 2}) {
    SCOPED_TRACE("levels " + std::to_string(levels));
    RefineOptions ro;
    ro.scheme = scheme;
    ro.levels = levels;
    DiagnosticSink rs;
    RefineReport report;
    auto refined = refineRig(rig, ro, rs, &report);
    ASSERT_TRUE(refined) << rs.formatAll();
    EXPECT_EQ(rs.formatAll(), "");
    const int m = meshIndex(*refined, "SkinCoord");
    ASSERT_GE(m, 0);
    const std::size_t got = refined->meshes()[static_cast<std::size_t>(m)].points.size();
    // One step: Loop V + E (triangulated), Catmull-Clark V + E + F. A second step starts from the
    // first's mesh: Loop V1 = V + E, E1 = 2E + 3F (triangles), Catmull-Clark V1 = V + E + F,
    // E1 = 2E + C, F1 = C.
    std::size_t expect;
    if (scheme == SubdivisionScheme::kLoop) {
      const std::size_t Et = E + extra_diagonals, Ft = triangles;
      expect = levels == 1 ? V + Et : (V + Et) + (2 * Et + 3 * Ft);
    } else {
      expect = levels == 1 ? V + E + F : (V + E + F) + (2 * E + corners) + corners;
    }
    EXPECT_EQ(got, expect);
    EXPECT_EQ(report.points_after, expect);

    // The refined canonical face is the canonical face subdivided; each expression's offsets are
    // its own face subdivided minus that (within the rig's tolerance of the mesh diagonal).
    const std::vector<Vec3> canon = subdivideAlone(h, rig.meshes()[0].points, scheme, levels);
    ASSERT_EQ(canon.size(), got);
    const auto& rc = refined->meshes()[static_cast<std::size_t>(m)];
    for (std::size_t v = 0; v < got; ++v) ASSERT_LT(length(rc.points[v] - canon[v]), 1e-5f) << v;
    const float tol = static_cast<float>(rig.tolerance()) * rc.diagonal + 2e-6f;
    for (std::size_t e = 0; e < exprs.size(); ++e) {
      const std::vector<Vec3> alone = subdivideAlone(h, expressionPoints(rig, 0, e), scheme, levels);
      const std::vector<Vec3> posed = expressionPoints(*refined, static_cast<std::size_t>(m), e);
      float worst = 0;
      for (std::size_t v = 0; v < got; ++v) worst = std::max(worst, length(posed[v] - alone[v]));
      EXPECT_LT(worst, tol) << exprs[e].name;
      EXPECT_EQ(refined->expressions()[e].name, exprs[e].name);
    }
    // The smile moves more points once refined (the smooth surface spreads it), never fewer.
    std::size_t before = 0, after = 0;
    for (const MeshDelta& d : rig.expressions()[0].meshes) before += d.indices.size();
    for (const MeshDelta& d : refined->expressions()[0].meshes) after += d.indices.size();
    EXPECT_GT(after, before);

    // The nod is a rigid change of Head: the same axis and angle.
    const auto& nod0 = rig.expressions()[3].rigid;
    const auto& nod1 = refined->expressions()[3].rigid;
    ASSERT_EQ(nod0.size(), 1u);
    ASSERT_EQ(nod1.size(), 1u);
    EXPECT_EQ(refined->transforms()[nod1[0].transform].key, "Head");
    EXPECT_NEAR(nod1[0].angle, 0.3f, 1e-6f);
    EXPECT_LT(length(nod1[0].axis - nod0[0].axis), 1e-6f);
    EXPECT_TRUE(refined->expressions()[3].meshes.empty());

    // Per-face colours: every refined face keeps its original face's colour, so the red faces are
    // the lip quads times what each quad becomes (Loop: 2 triangles x 4 per step; Catmull-Clark:
    // 4 quads per step).
    NodeKeys keys = computeNodeKeys(refined->canonicalScene());
    const Node* ifs = keys.by_key.at("Skin");
    std::size_t red = 0, lips = 0;
    for (std::int32_t c : ifs->value("colorIndex").ints()) red += c == 1;
    for (std::int32_t c : h.face_color) lips += c == 1;
    ASSERT_GT(lips, 0u);
    const std::size_t per_step = 4;
    std::size_t grow = scheme == SubdivisionScheme::kLoop ? 2 : 1;
    for (int l = 0; l < levels; ++l) grow *= per_step;
    EXPECT_EQ(red, lips * grow);
    EXPECT_FALSE(ifs->value("colorPerVertex").asBool());
  }
}

std::string schemeName(const ::testing::TestParamInfo<SubdivisionScheme>& p) {
  return p.param == SubdivisionScheme::kLoop ? "Loop" : "CatmullClark";
}

INSTANTIATE_TEST_SUITE_P(Schemes, Refine, ::testing::Values(SubdivisionScheme::kLoop, SubdivisionScheme::kCatmullClark),
                         schemeName);

}  // namespace
}  // namespace iface
