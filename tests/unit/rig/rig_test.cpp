// The face rig: extraction, posing, weights, errors and the rig file. Expected numbers are worked
// out by hand from the paper's rules (section 3) and clause 6.52 (Transform).
#include "iface/rig/rig.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "exporters/vrml/writer.h"
#include "iface/geom/flatten.h"
#include "iface/rig/keys.h"
#include "iface/scene/scene_compare.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

constexpr float kPi = 3.14159265358979f;

// A canonical face: a quad in a DEF'd Transform whose center is at (1,0,0), a Material, and an
// unnamed Transform (matched by its path).
std::string face(const std::string& point2 = "1 1 0", const std::string& rot = "0 0 1 0", const std::string& scale = "1 1 1",
                 const std::string& color = "0.8 0.6 0.5", const std::string& eye = "0 0 0") {
  return "#VRML V2.0 utf8\n"
         "DEF Head Transform { center 1 0 0 rotation " + rot + " scale " + scale + " children [\n"
         "  Shape { appearance Appearance { material DEF Skin Material { diffuseColor " + color + " } }\n"
         "    geometry IndexedFaceSet { coord DEF Mesh Coordinate { point [ 0 0 0, 1 0 0, " + point2 + ", 0 1 0 ] }\n"
         "      coordIndex [ 0 1 2 3 -1 ] } }\n"
         "  Transform { translation " + eye + " children Shape { geometry Sphere { radius 0.1 } } }\n"
         "] }\n";
}

struct Files {
  std::vector<test::Parsed> parsed;
  std::vector<std::string> names;
  const Scene& scene(std::size_t i) const { return *parsed[i].scene; }
};

std::unique_ptr<FaceRig> makeRig(const std::vector<std::pair<std::string, std::string>>& exprs, DiagnosticSink& sink,
                                 Files& keep, const std::string& canonical = face()) {
  keep.parsed.push_back(test::parse(canonical, {}, "canonical.wrl"));
  std::vector<const Scene*> scenes;
  for (const auto& [name, text] : exprs) {
    keep.parsed.push_back(test::parse(text, {}, name + ".wrl"));
    keep.names.push_back(name);
  }
  for (const auto& p : keep.parsed) EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  for (std::size_t i = 1; i < keep.parsed.size(); ++i) scenes.push_back(keep.parsed[i].scene.get());
  return FaceRig::extract(*keep.parsed[0].scene, keep.names, scenes, ExtractOptions{}, sink);
}

std::vector<std::pair<std::string, std::string>> standardExpressions() {
  return {{"lift", face("1 1.5 0")},                        // point 2 up by 0.5
          {"turn", face("1 1 0", "0 0 1 1.5707963")},       // 90 degrees about Z
          {"grow", face("1 1 0", "0 0 1 0", "2 2 2")},      // scale x2
          {"flush", face("1 1 0", "0 0 1 0", "1 1 1", "1 0.5 0.5")},
          {"look", face("1 1 0", "0 0 1 0", "1 1 1", "0.8 0.6 0.5", "0 0 0.25")}};
}

TEST(Rig, ExtractsSparseDeltasRigidChangesAndFields) {
  DiagnosticSink sink;
  Files keep;
  auto rig = makeRig(standardExpressions(), sink, keep);
  ASSERT_NE(rig, nullptr) << sink.formatAll();
  EXPECT_EQ(rig->expressionNames(), (std::vector<std::string>{"lift", "turn", "grow", "flush", "look"}));
  ASSERT_EQ(rig->meshes().size(), 1u);
  EXPECT_EQ(rig->meshes()[0].key, "Mesh");
  // Bounding box 1 x 1 x 0: diagonal sqrt(2).
  EXPECT_NEAR(rig->meshes()[0].diagonal, std::sqrt(2.0f), 1e-6f);
  ASSERT_EQ(rig->transforms().size(), 2u);
  EXPECT_EQ(rig->transforms()[0].key, "Head");
  EXPECT_EQ(rig->transforms()[1].key, "Head.children[1]");  // no DEF: the path from Head

  const Expression& lift = rig->expressions()[0];
  ASSERT_EQ(lift.meshes.size(), 1u);
  EXPECT_EQ(lift.meshes[0].indices, (std::vector<std::uint32_t>{2}));  // only the vertex that moved
  EXPECT_EQ(lift.meshes[0].offsets[0], Vec3(0, 0.5f, 0));
  EXPECT_TRUE(lift.rigid.empty());

  const Expression& turn = rig->expressions()[1];
  ASSERT_EQ(turn.rigid.size(), 1u);
  EXPECT_EQ(turn.rigid[0].transform, 0u);
  EXPECT_NEAR(turn.rigid[0].axis.z, 1.0f, 1e-6f);
  EXPECT_NEAR(turn.rigid[0].angle, kPi / 2, 1e-6f);
  EXPECT_TRUE(turn.meshes.empty());

  const Expression& grow = rig->expressions()[2];
  ASSERT_EQ(grow.rigid.size(), 1u);
  EXPECT_EQ(grow.rigid[0].scale_ratio, Vec3(2, 2, 2));
  EXPECT_EQ(grow.rigid[0].angle, 0.0f);

  // A Material colour is a colour delta in linear light (docs/rig.md): 0.8 0.6 0.5 -> 1 0.5 0.5
  // (sRGB) is, decoded by IEC 61966-2-1, 0.603827 0.318547 0.214041 -> 1 0.214041 0.214041.
  const Expression& flush = rig->expressions()[3];
  EXPECT_TRUE(flush.fields.empty());
  ASSERT_EQ(flush.colors.size(), 1u);
  const RigColor& f = rig->colors()[flush.colors[0].color];
  EXPECT_EQ(f.node_key, "Skin");
  EXPECT_EQ(f.field, "diffuseColor");
  EXPECT_TRUE(f.is_material);
  ASSERT_EQ(flush.colors[0].offsets.size(), 1u);
  EXPECT_NEAR(flush.colors[0].offsets[0].x, 1 - 0.603827f, 1e-5f);
  EXPECT_NEAR(flush.colors[0].offsets[0].y, 0.214041f - 0.318547f, 1e-5f);
  EXPECT_NEAR(flush.colors[0].offsets[0].z, 0.0f, 1e-6f);

  const Expression& look = rig->expressions()[4];
  ASSERT_EQ(look.rigid.size(), 1u);
  EXPECT_EQ(look.rigid[0].transform, 1u);
  EXPECT_NEAR(look.rigid[0].translation.z, 0.25f, 1e-6f);
  EXPECT_TRUE(sink.diagnostics().empty()) << sink.formatAll();
}

TEST(Rig, WeightsScaleLinearlyAndNegativeGivesTheOpposite) {
  DiagnosticSink sink;
  Files keep;
  auto rig = makeRig(standardExpressions(), sink, keep);
  ASSERT_NE(rig, nullptr);
  PosedRig p;
  std::vector<float> w = {-1.0f, 0, 0, 0.5f, 0};
  rig->pose(w, p);
  EXPECT_EQ(p.points[0][2], Vec3(1, 0.5f, 0));  // 1 + (-1)(0.5)
  // Colours blend in linear light: 0.603827 + 0.5(0.396173) = 0.801914 and
  // 0.318547 + 0.5(-0.104506) = 0.266294 (decoded values above).
  EXPECT_NEAR(p.colors[0][0].x, 0.801914f, 1e-5f);
  EXPECT_NEAR(p.colors[0][0].y, 0.266294f, 1e-5f);
  // Scale goes as ratio^w: 2^0.5 = 1.41421356; 2^-1 = 0.5.
  rig->pose(std::vector<float>{0, 0, 0.5f}, p);
  EXPECT_NEAR(p.transforms[0].scale.x, 1.41421356f, 1e-6f);
  rig->pose(std::vector<float>{0, 0, -1.0f}, p);
  EXPECT_NEAR(p.transforms[0].scale.y, 0.5f, 1e-6f);
  // A rotation's angle scales linearly about its axis: w = 0.5 gives 45 degrees about Z.
  rig->pose(std::vector<float>{0, 0.5f}, p);
  double ax, ay, az, angle;
  p.transforms[0].rotation.toAxisAngle(ax, ay, az, angle);
  EXPECT_NEAR(angle, kPi / 4, 1e-6);
  EXPECT_NEAR(az, 1.0, 1e-6);
  // The rotation is about the transform's center (1,0,0): the point (2,0,0) turns 45 degrees
  // about it to (1 + cos45, sin45, 0) = (1.7071068, 0.7071068, 0).
  auto scene = rig->poseScene(std::vector<float>{0, 0.5f});
  auto items = flattenScene(*scene);
  Vec3 q = items[0].world.transformPoint({2, 0, 0});
  EXPECT_NEAR(q.x, 1.7071068f, 1e-5f);
  EXPECT_NEAR(q.y, 0.7071068f, 1e-5f);
}

TEST(Rig, CombiningIsOrderIndependent) {
  // Two rotations about different axes and two vertex offsets, combined in two listed orders.
  std::string r1 = face("1 1 0", "1 0 0 0.3");
  std::string r2 = face("1 1 0", "0 1 0 0.5");
  std::string a = face("1 1.25 0"), b = face("1.5 1 0");
  DiagnosticSink s1, s2;
  Files k1, k2;
  auto one = makeRig({{"r1", r1}, {"r2", r2}, {"a", a}, {"b", b}}, s1, k1);
  auto two = makeRig({{"b", b}, {"a", a}, {"r2", r2}, {"r1", r1}}, s2, k2);
  ASSERT_TRUE(one && two);
  PosedRig p1, p2;
  one->pose(std::vector<float>{0.7f, -1.3f, 2.0f, 0.4f}, p1);
  two->pose(std::vector<float>{0.4f, 2.0f, -1.3f, 0.7f}, p2);
  EXPECT_EQ(p1.points[0], p2.points[0]);
  EXPECT_EQ(p1.points[0][2], Vec3(1.2f, 1.5f, 0));  // x 1 + 0.4(0.5); y 1 + 2(0.25)
  Quat d = p1.transforms[0].rotation * p2.transforms[0].rotation.conjugate();
  EXPECT_NEAR(std::fabs(d.w), 1.0, 1e-9);
  // A rotation about one axis scales its angle: 2.5 * 0.3 about X.
  DiagnosticSink s3;
  Files k3;
  auto same = makeRig({{"r1", r1}}, s3, k3);
  ASSERT_NE(same, nullptr);
  PosedRig p3;
  same->pose(std::vector<float>{2.5f}, p3);
  double ax, ay, az, angle;
  p3.transforms[0].rotation.toAxisAngle(ax, ay, az, angle);
  EXPECT_NEAR(angle, 0.75, 1e-6);  // 2.5 * 0.3
}

TEST(Rig, PoseAtWeightOneReproducesTheExpressionFile) {
  DiagnosticSink sink;
  Files keep;
  auto exprs = standardExpressions();
  auto rig = makeRig(exprs, sink, keep);
  ASSERT_NE(rig, nullptr);
  for (std::size_t e = 0; e < exprs.size(); ++e) {
    std::vector<float> w(exprs.size(), 0.0f);
    w[e] = 1;
    auto posed = rig->poseScene(w);
    // Compare the world positions of every drawn vertex with the expression file's.
    auto a = flattenScene(*posed);
    auto b = flattenScene(keep.scene(e + 1));
    ASSERT_EQ(a.size(), b.size());
    NodeKeys ka = computeNodeKeys(*posed), kb = computeNodeKeys(keep.scene(e + 1));
    const auto& pa = ka.by_key.at("Mesh")->value("point").floats();
    const auto& pb = kb.by_key.at("Mesh")->value("point").floats();
    ASSERT_EQ(pa.size(), pb.size());
    for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_NEAR(pa[i], pb[i], 1e-5 * std::sqrt(2.0)) << exprs[e].first;
    for (std::size_t d = 0; d < a.size(); ++d)
      for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 1, 0}, Vec3{0.3f, 0.2f, 0.1f}}) {
        Vec3 x = a[d].world.transformPoint(p), y = b[d].world.transformPoint(p);
        EXPECT_NEAR(length(x - y), 0, 1e-5) << exprs[e].first;
      }
  }
  // All zeros: the canonical face.
  auto zero = rig->poseScene(std::vector<float>(exprs.size(), 0.0f));
  std::string why;
  auto canonical_back = test::parse(writeVrml(rig->canonicalScene()));
  EXPECT_EQ(writeVrml(*zero), writeVrml(rig->canonicalScene()));
}

TEST(Rig, MismatchesAreErrorsWithBothPositions) {
  {  // different point counts
    DiagnosticSink sink;
    Files keep;
    std::string five = face();
    five.replace(five.find("0 1 0 ] }"), 9, "0 1 0, 2 2 2 ] }");
    EXPECT_EQ(makeRig({{"x", five}}, sink, keep), nullptr);
    EXPECT_THAT(sink.formatAll(), ::testing::HasSubstr("x.wrl:4:59: error: Coordinate 'Mesh' has 5 points here but 4 in "
                                                       "the canonical face (canonical.wrl:4:46)"));
  }
  {  // changed coordIndex
    DiagnosticSink sink;
    Files keep;
    std::string other = face();
    other.replace(other.find("0 1 2 3 -1"), 10, "0 1 3 2 -1");
    EXPECT_EQ(makeRig({{"x", other}}, sink, keep), nullptr);
    EXPECT_THAT(sink.formatAll(), ::testing::HasSubstr("x.wrl:5:7: error: 'coordIndex' of IndexedFaceSet "
                                                       "'Head.children[0].geometry' differs from the canonical face "
                                                       "(canonical.wrl:5:7): expressions must keep the topology"));
  }
  {  // a node missing, a node added, a changed type
    DiagnosticSink sink;
    Files keep;
    std::string missing = face();
    missing.replace(missing.find("  Transform { translation"), 0, "");
    missing.replace(missing.find("Transform { translation 0 0 0 children Shape { geometry Sphere { radius 0.1 } } }"), 81,
                    "Group { children Shape { geometry Sphere { radius 0.1 } } }");
    EXPECT_EQ(makeRig({{"x", missing}}, sink, keep), nullptr);
    std::string all = sink.formatAll();
    EXPECT_THAT(all, ::testing::HasSubstr("x.wrl:6:3: error: 'Head.children[1]' is a Group here but a Transform in the "
                                          "canonical face (canonical.wrl:6:3)"));
  }
  {
    DiagnosticSink sink;
    Files keep;
    std::string fewer = face();
    fewer.replace(fewer.find("appearance Appearance { material DEF Skin Material { diffuseColor 0.8 0.6 0.5 } }"), 84, "");
    EXPECT_EQ(makeRig({{"x", fewer}}, sink, keep), nullptr);
    EXPECT_THAT(sink.formatAll(), ::testing::HasSubstr("x.wrl:3:3: error: Appearance 'Head.children[0].appearance' of "
                                                       "the canonical face (canonical.wrl:3:22) is missing in this expression"));
    DiagnosticSink sink2;
    Files keep2;
    std::string more = face();
    more.replace(more.rfind("] }\n"), 0, "  WorldInfo {}\n");
    EXPECT_EQ(makeRig({{"x", more}}, sink2, keep2), nullptr);
    EXPECT_THAT(sink2.formatAll(), ::testing::HasSubstr("x.wrl:7:3: error: WorldInfo 'Head.children[2]' is not in the "
                                                        "canonical face (canonical.wrl): a node was added"));
  }
  {  // a changed string is a warning, and the rig is still made
    DiagnosticSink sink;
    Files keep;
    std::string renamed = "#VRML V2.0 utf8\nWorldInfo { title \"b\" }\n";
    auto rig = makeRig({{"x", renamed}}, sink, keep, "#VRML V2.0 utf8\nWorldInfo { title \"a\" }\n");
    EXPECT_NE(rig, nullptr);
    EXPECT_THAT(sink.formatAll(), ::testing::HasSubstr("warning: SFString field 'title' of '#0' differs from the canonical "
                                                       "face; only numeric changes are carried into the rig"));
  }
}

TEST(Rig, FileRoundTripAndCorruption) {
  DiagnosticSink sink;
  Files keep;
  auto rig = makeRig(standardExpressions(), sink, keep);
  ASSERT_NE(rig, nullptr);
  std::string bytes = rig->toBytes();
  EXPECT_EQ(bytes.substr(0, 5), "IFRIG");
  DiagnosticSink rs;
  auto back = FaceRig::fromBytes(bytes, "r.rig", rs);
  ASSERT_NE(back, nullptr) << rs.formatAll();
  EXPECT_EQ(back->expressionNames(), rig->expressionNames());
  EXPECT_EQ(back->toBytes(), bytes);
  PosedRig a, b;
  std::vector<float> w = {0.3f, -0.7f, 1.1f, 0.5f, 2.0f};
  rig->pose(w, a);
  back->pose(w, b);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.fields, b.fields);
  EXPECT_EQ(a.colors, b.colors);
  // Every truncation is an error, never a crash.
  for (std::size_t cut = 0; cut < bytes.size(); cut += 7) {
    DiagnosticSink cs;
    EXPECT_EQ(FaceRig::fromBytes(bytes.substr(0, cut), "r.rig", cs), nullptr) << cut;
    EXPECT_TRUE(cs.hasErrors());
  }
  DiagnosticSink bs;
  std::string bad = bytes;
  bad[8] = 9;  // version 9
  EXPECT_EQ(FaceRig::fromBytes(bad, "r.rig", bs), nullptr);
  EXPECT_EQ(bs.formatAll(), "r.rig: error: rig file: version 9 is not supported (this build reads version 1)\n");
}

TEST(Rig, WeightsFromSettings) {
  DiagnosticSink sink;
  Files keep;
  auto rig = makeRig(standardExpressions(), sink, keep);
  std::vector<float> w;
  EXPECT_TRUE(weightsFromSettings(*rig, {"turn=0.5", "look=-2"}, w).ok());
  EXPECT_EQ(w, (std::vector<float>{0, 0.5f, 0, 0, -2}));
  Result<void> bad = weightsFromSettings(*rig, {"nope=1", "lift=x"}, w);
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.error(), "unknown expression 'nope'; 'lift=x' needs NAME=NUMBER");
}

}  // namespace
}  // namespace iface
