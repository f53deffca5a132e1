// The sample head (docs/sample-head.md): the generator's files parse cleanly, every expression is
// the canonical scene with numbers changed, and each expression moves what its name says (paper
// section 3's BLE; left is the character's left, +X).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "iface/rig/rig.h"
#include "parsers/vrml97/parser.h"
#include "support/test_support.h"

namespace iface {
namespace {

// The paper's 17 BLE expressions in its order (section 3), then the head's vascular expressions
// (colour deltas; the paper's conclusion).
const std::vector<std::string> kPaper = {
    "eyes_up",        "eyes_left",       "eyebrow_left", "eyebrow_right", "blink_left", "blink_right",
    "lower_lid_left", "lower_lid_right", "sneer_left",   "sneer_right",   "smile_left", "smile_right",
    "mouth_ahh",      "mouth_ohh",       "head_rot_z",   "head_rot_y",    "head_rot_x"};
const std::vector<std::string> kVascular = {"blush", "flush", "pale"};
const std::vector<std::string> kBle = [] {
  std::vector<std::string> v = kPaper;
  v.insert(v.end(), kVascular.begin(), kVascular.end());
  return v;
}();

struct Head {
  std::string dir;
  std::unique_ptr<Scene> canonical;
  std::vector<std::unique_ptr<Scene>> expressions;
  std::unique_ptr<FaceRig> rig;
};

// Runs the generator and extracts a rig from its files.
Head makeHead() {
  Head h;
  Head* out = &h;
  // One directory per process: ctest runs the test cases in parallel processes.
  out->dir = test::tempDir("sample-head-" + std::to_string(::getpid()));
  auto r = test::run(std::string("'") + IFACE_MAKE_HEAD + "' '" + out->dir + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  DiagnosticSink sink;
  out->canonical = parseVrmlFile(out->dir + "/canonical.wrl", {}, sink);
  std::vector<const Scene*> ptrs;
  for (const std::string& n : kBle) {
    out->expressions.push_back(parseVrmlFile(out->dir + "/" + n + ".wrl", {}, sink));
    ptrs.push_back(out->expressions.back().get());
  }
  EXPECT_EQ(sink.diagnostics().size(), 0u) << sink.formatAll();
  DiagnosticSink rsink;
  out->rig = FaceRig::extract(*out->canonical, kBle, ptrs, ExtractOptions{}, rsink);
  EXPECT_FALSE(rsink.hasErrors()) << rsink.formatAll();
  EXPECT_EQ(rsink.warningCount(), 0u) << rsink.formatAll();
  return h;
}

// Generated once for all the tests (it takes a moment).
const Head& head() {
  static const Head h = makeHead();
  return h;
}

const Expression& expr(const std::string& name) {
  const FaceRig& rig = *head().rig;
  return rig.expressions()[static_cast<std::size_t>(rig.find(name))];
}

std::set<std::string> movedMeshes(const Expression& e) {
  std::set<std::string> s;
  for (const MeshDelta& d : e.meshes) s.insert(head().rig->meshes()[d.mesh].key);
  return s;
}
std::set<std::string> movedTransforms(const Expression& e) {
  std::set<std::string> s;
  for (const RigidDelta& d : e.rigid) s.insert(head().rig->transforms()[d.transform].key);
  return s;
}
// The mean offset and mean position of the moved points of one mesh.
struct MeshMotion {
  std::size_t count = 0;
  Vec3 mean_offset, mean_position;
};
MeshMotion motion(const Expression& e, const std::string& mesh_key) {
  MeshMotion m;
  for (const MeshDelta& d : e.meshes) {
    const RigMesh& rm = head().rig->meshes()[d.mesh];
    if (rm.key != mesh_key) continue;
    for (std::size_t i = 0; i < d.indices.size(); ++i) {
      m.mean_offset += d.offsets[i];
      m.mean_position += rm.points[d.indices[i]];
      ++m.count;
    }
  }
  if (m.count) {
    m.mean_offset = m.mean_offset / static_cast<float>(m.count);
    m.mean_position = m.mean_position / static_cast<float>(m.count);
  }
  return m;
}

TEST(SampleHead, OrderFileListsThePapersExpressions) {
  std::ifstream in(head().dir + "/order.txt");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  EXPECT_EQ(lines, kBle);
}

TEST(SampleHead, EveryFileParsesWithoutDiagnosticsAndIfaceCheckPasses) {
  ASSERT_NE(head().canonical, nullptr);
  std::string files = "'" + head().dir + "/canonical.wrl'";
  for (const std::string& n : kBle) files += " '" + head().dir + "/" + n + ".wrl'";
  auto r = test::run("'" + test::ifaceBinary() + "' check " + files);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST(SampleHead, ExpressionsAreTheCanonicalSceneWithNumbersChanged) {
  // Extraction succeeded without errors (same nodes, same point counts, same coordIndex); and
  // every expression changed something.
  ASSERT_NE(head().rig, nullptr);
  EXPECT_EQ(head().rig->expressionNames(), kBle);
  for (const std::string& n : kPaper) {
    const Expression& e = expr(n);
    EXPECT_TRUE(!e.meshes.empty() || !e.rigid.empty()) << n;
    EXPECT_TRUE(e.fields.empty()) << n << " changed a field other than points or transforms";
    EXPECT_TRUE(e.colors.empty()) << n << " changed colours";
  }
  // The vascular expressions change colours and nothing else.
  for (const std::string& n : kVascular) {
    const Expression& e = expr(n);
    EXPECT_FALSE(e.colors.empty()) << n;
    EXPECT_TRUE(e.meshes.empty() && e.rigid.empty() && e.fields.empty()) << n;
  }
}

// The colours an expression changes on one colour set (a Color node's key or a Material's), the
// mean canonical position of the changed vertices (for a Color node) and the mean linear offset.
struct ColorChange {
  std::size_t count = 0, total = 0;
  Vec3 mean_position, mean_offset;
};
ColorChange colorChange(const std::string& expression, const std::string& node_key) {
  ColorChange c;
  const FaceRig& rig = *head().rig;
  for (const ColorDelta& d : expr(expression).colors) {
    const RigColor& rc = rig.colors()[d.color];
    if (rc.node_key != node_key) continue;
    c.total = rc.linear.size();
    for (std::size_t i = 0; i < d.indices.size(); ++i) {
      c.mean_offset += d.offsets[i];
      if (rc.mesh >= 0) c.mean_position += rig.meshes()[static_cast<std::size_t>(rc.mesh)].points[d.indices[i]];
      ++c.count;
    }
  }
  if (c.count) {
    c.mean_offset = c.mean_offset / static_cast<float>(c.count);
    c.mean_position = c.mean_position / static_cast<float>(c.count);
  }
  return c;
}

TEST(SampleHead, VascularExpressionsColourTheirAnatomicalRegions) {
  // Blush: the cheeks and the nose on the skin (the front of the face, both sides alike, between
  // the eyes (y 0.12) and the mouth), and the ears; not the forehead, neck or lips.
  ColorChange skin = colorChange("blush", "SkinColors");
  ASSERT_GT(skin.count, 50u);
  EXPECT_LT(skin.count, skin.total / 5) << "a blush is regional, not the whole skin";
  EXPECT_NEAR(skin.mean_position.x, 0, 0.02);
  EXPECT_GT(skin.mean_position.z, 0.5f);
  EXPECT_LT(skin.mean_position.y, 0.0f);
  EXPECT_GT(skin.mean_position.y, -0.35f);
  EXPECT_GT(skin.mean_offset.x, 0.0f);  // redder: red up, green and blue down
  EXPECT_LT(skin.mean_offset.y, 0.0f);
  EXPECT_LT(skin.mean_offset.z, 0.0f);
  for (const char* ear : {"LeftEarColors", "RightEarColors"}) {
    ColorChange e = colorChange("blush", ear);
    EXPECT_EQ(e.count, e.total) << ear;
    EXPECT_GT(e.mean_offset.x - e.mean_offset.y, 0.05f) << ear;
  }
  EXPECT_EQ(colorChange("blush", "NeckColors").count, 0u);
  EXPECT_EQ(colorChange("blush", "LipMaterial").count, 0u);
  // Its changed skin points: every one in front (z > 0.25) and below the brows.
  const FaceRig& rig = *head().rig;
  for (const ColorDelta& d : expr("blush").colors) {
    const RigColor& rc = rig.colors()[d.color];
    if (rc.node_key != "SkinColors") continue;
    for (std::uint32_t i : d.indices) {
      const Vec3& p = rig.meshes()[static_cast<std::size_t>(rc.mesh)].points[i];
      EXPECT_GT(p.z, 0.25f) << i;
      EXPECT_LT(p.y, 0.15f) << i;
    }
  }

  // Flush: the neck all round, the forehead, and the whole face a little — more skin than blush.
  ColorChange neck = colorChange("flush", "NeckColors");
  EXPECT_EQ(neck.count, neck.total);
  EXPECT_GT(neck.mean_offset.x - neck.mean_offset.y, 0.05f);
  ColorChange face = colorChange("flush", "SkinColors");
  EXPECT_GT(face.count, skin.count);
  EXPECT_GT(face.mean_offset.x, 0.0f);
  EXPECT_LT(face.mean_offset.y, 0.0f);

  // Pale: the lips' material loses its red (toward grey-pink), the cheeks their colour: green
  // and blue up more than red (toward an ashen tone).
  ColorChange lips = colorChange("pale", "LipMaterial");
  ASSERT_EQ(lips.count, 1u);
  EXPECT_LT(lips.mean_offset.x, 0.0f);
  EXPECT_GT(lips.mean_offset.y, 0.05f);
  ColorChange cheeks = colorChange("pale", "SkinColors");
  ASSERT_GT(cheeks.count, 50u);
  EXPECT_GT(cheeks.mean_offset.y, cheeks.mean_offset.x);
  EXPECT_GT(cheeks.mean_offset.z, 0.0f);
  EXPECT_GT(cheeks.mean_position.z, 0.3f);
}

// `iface rig info` lists each expression's colour changes: the set and how many colours, as the
// rig holds them (and in the text form, the same counts).
TEST(SampleHead, RigInfoListsTheColourChanges) {
  const std::string path = head().dir + "/head.rig";
  ASSERT_TRUE(head().rig->save(path).ok());
  auto json = test::run("'" + test::ifaceBinary() + "' rig info '" + path + "' --json");
  ASSERT_EQ(json.status, 0) << json.err;
  auto text = test::run("'" + test::ifaceBinary() + "' rig info '" + path + "'");
  ASSERT_EQ(text.status, 0) << text.err;
  const FaceRig& rig = *head().rig;
  std::size_t listed = 0;
  for (const std::string& n : kVascular) {
    std::string want = "\"name\": \"" + n + "\"";
    const std::size_t at = json.out.find(want);
    ASSERT_NE(at, std::string::npos) << n;
    for (const ColorDelta& d : expr(n).colors) {
      const RigColor& rc = rig.colors()[d.color];
      const std::string entry = "{\"node\": \"" + rc.node_key + "\", \"field\": \"" + rc.field +
                                "\", \"changed\": " + std::to_string(d.indices.size()) + "}";
      EXPECT_NE(json.out.find(entry, at), std::string::npos) << n << ": " << entry;
      EXPECT_NE(text.out.find(rc.node_key + "." + rc.field + ": " + std::to_string(d.indices.size()) + " colour(s)"),
                std::string::npos)
          << n;
      ++listed;
    }
  }
  EXPECT_EQ(listed, 9u);  // blush: skin and two ears; flush: skin, two ears, neck; pale: skin, lips
}

TEST(SampleHead, SizeAndNames) {
  std::size_t points = 0;
  for (const RigMesh& m : head().rig->meshes()) points += m.points.size();
  EXPECT_GE(points, 3000u);
  EXPECT_LE(points, 8000u);
  std::set<std::string> defs;
  forEachNode(head().canonical->root, false, [&](Node* n) {
    if (!n->def_name.empty()) defs.insert(n->def_name);
  });
  for (const char* name :
       {"Head",        "Skin",         "LeftEye",      "RightEye",      "LeftBrow",      "RightBrow",
        "LeftEyeball", "RightEyeball", "LeftUpperLid", "LeftLowerLid",  "RightUpperLid", "RightLowerLid",
        "UpperLip",    "LowerLip",     "UpperTeeth",   "LowerTeeth",    "MouthCavity",   "LeftEar",
        "RightEar",    "Neck",         "LeftBrowHair", "RightBrowHair", "SkinCoord",     "SkinMaterial",
        "LipMaterial", "EyeMaterial",  "BrowMaterial"})
    EXPECT_TRUE(defs.count(name)) << name;
  // The head pivots at the neck: below the chin (the lowest lip point), above the neck's end.
  const auto& tr = head().rig->transforms();
  auto it = std::find_if(tr.begin(), tr.end(), [](const RigTransform& t) { return t.key == "Head"; });
  ASSERT_NE(it, tr.end());
  float lowest_lip = 1e9f;
  for (const RigMesh& m : head().rig->meshes())
    if (m.key == "LowerLipCoord")
      for (const Vec3& p : m.points) lowest_lip = std::min(lowest_lip, p.y);
  EXPECT_LT(it->center.y, lowest_lip - 0.3f);
  // The left eye is on the character's left, +X.
  auto left = std::find_if(tr.begin(), tr.end(), [](const RigTransform& t) { return t.key == "LeftEye"; });
  ASSERT_NE(left, tr.end());
  EXPECT_GT(left->translation.x, 0);
}

TEST(SampleHead, EveryMeshIsConsistentlyWound) {
  // Each directed edge is used by at most one face: neighbouring faces agree on their winding and
  // no edge is shared by three faces (what OpenMesh needs to take the mesh whole).
  int meshes = 0;
  forEachNode(head().canonical->root, false, [&](Node* n) {
    if (n->type->name != "IndexedFaceSet") return;
    ++meshes;
    std::map<std::pair<int, int>, int> directed;
    std::vector<int> face;
    auto flush = [&] {
      for (std::size_t k = 0; k < face.size(); ++k) ++directed[{face[k], face[(k + 1) % face.size()]}];
      face.clear();
    };
    for (std::int32_t v : n->value("coordIndex").ints()) {
      if (v < 0)
        flush();
      else
        face.push_back(v);
    }
    flush();
    for (const auto& [edge, count] : directed)
      EXPECT_EQ(count, 1) << n->loc.line << ": edge " << edge.first << "-" << edge.second;
  });
  EXPECT_EQ(meshes, 17);
}

TEST(SampleHead, EyeMovementsAreRigidRotationsOfBothEyes) {
  for (const char* n : {"eyes_up", "eyes_left"}) {
    const Expression& e = expr(n);
    EXPECT_TRUE(e.meshes.empty()) << n;
    EXPECT_EQ(movedTransforms(e), (std::set<std::string>{"LeftEye", "RightEye"})) << n;
    for (const RigidDelta& d : e.rigid) {
      // Where the eye's forward direction (+Z) goes.
      Vec3 fwd = Quat::fromAxisAngle(d.axis.x, d.axis.y, d.axis.z, d.angle).rotate({0, 0, 1});
      if (std::string(n) == "eyes_up")
        EXPECT_GT(fwd.y, 0.2f);
      else
        EXPECT_GT(fwd.x, 0.2f);  // the character's left
      EXPECT_NEAR(length(d.translation), 0, 1e-6);
    }
  }
}

TEST(SampleHead, EyebrowsAreRigidRotationsOfOneBrowEach) {
  EXPECT_EQ(movedTransforms(expr("eyebrow_left")), (std::set<std::string>{"LeftBrow"}));
  EXPECT_EQ(movedTransforms(expr("eyebrow_right")), (std::set<std::string>{"RightBrow"}));
  EXPECT_TRUE(expr("eyebrow_left").meshes.empty());
  // Mirror images: the same angle about opposite Z axes.
  const RigidDelta &l = expr("eyebrow_left").rigid[0], &r = expr("eyebrow_right").rigid[0];
  EXPECT_NEAR(l.angle, r.angle, 1e-5);
  EXPECT_NEAR(l.axis.z, -r.axis.z, 1e-5);
}

TEST(SampleHead, LidsMoveOnlyTheirOwnLid) {
  EXPECT_EQ(movedMeshes(expr("blink_left")), (std::set<std::string>{"LeftUpperLidCoord"}));
  EXPECT_EQ(movedMeshes(expr("blink_right")), (std::set<std::string>{"RightUpperLidCoord"}));
  EXPECT_EQ(movedMeshes(expr("lower_lid_left")), (std::set<std::string>{"LeftLowerLidCoord"}));
  EXPECT_EQ(movedMeshes(expr("lower_lid_right")), (std::set<std::string>{"RightLowerLidCoord"}));
  EXPECT_LT(motion(expr("blink_left"), "LeftUpperLidCoord").mean_offset.y, -0.01f);      // closes down
  EXPECT_GT(motion(expr("lower_lid_left"), "LeftLowerLidCoord").mean_offset.y, 0.005f);  // rises
}

TEST(SampleHead, MouthExpressionsOnTheNamedSide) {
  for (const char* side : {"left", "right"}) {
    const float sign = std::string(side) == "left" ? 1.0f : -1.0f;
    for (const char* what : {"sneer_", "smile_"}) {
      std::string n = std::string(what) + side;
      MeshMotion m = motion(expr(n), "SkinCoord");
      ASSERT_GT(m.count, 50u) << n;
      EXPECT_GT(sign * m.mean_position.x, 0.05f) << n;  // the moved skin is on that side
      EXPECT_GT(m.mean_offset.y, 0) << n;               // and goes up
      EXPECT_TRUE(expr(n).rigid.empty()) << n;
    }
  }
  // Mirror pairs move (nearly) the same number of points.
  for (const char* what : {"sneer_", "smile_"}) {
    double l = static_cast<double>(motion(expr(std::string(what) + "left"), "SkinCoord").count);
    double r = static_cast<double>(motion(expr(std::string(what) + "right"), "SkinCoord").count);
    EXPECT_NEAR(l / r, 1.0, 0.03) << what;
  }
  // "Ahh": the lower lip and lower teeth drop; the upper teeth stay.
  EXPECT_LT(motion(expr("mouth_ahh"), "LowerLipCoord").mean_offset.y, -0.05f);
  EXPECT_LT(motion(expr("mouth_ahh"), "LowerTeethCoord").mean_offset.y, -0.05f);
  EXPECT_EQ(movedMeshes(expr("mouth_ahh")).count("UpperTeethCoord"), 0u);
  // "Ohh": the lips come forward.
  EXPECT_GT(motion(expr("mouth_ohh"), "UpperLipCoord").mean_offset.z, 0.02f);
  EXPECT_GT(motion(expr("mouth_ohh"), "LowerLipCoord").mean_offset.z, 0.02f);
}

TEST(SampleHead, HeadRotationsTurnTheHeadThirtyDegreesAboutTheirAxis) {
  const std::map<std::string, Vec3> axes = {
      {"head_rot_x", {1, 0, 0}}, {"head_rot_y", {0, 1, 0}}, {"head_rot_z", {0, 0, 1}}};
  for (const auto& [name, axis] : axes) {
    const Expression& e = expr(name);
    EXPECT_TRUE(e.meshes.empty()) << name;
    ASSERT_EQ(movedTransforms(e), (std::set<std::string>{"Head"})) << name;
    EXPECT_NEAR(e.rigid[0].angle, 30 * 3.14159265f / 180, 1e-4) << name;  // 30 degrees in radians
    EXPECT_NEAR(dot(e.rigid[0].axis, axis), 1, 1e-5) << name;
  }
}

TEST(SampleHead, GeneratorIsDeterministic) {
  std::string again = test::tempDir("sample-head-again-" + std::to_string(::getpid()));
  auto r = test::run(std::string("'") + IFACE_MAKE_HEAD + "' '" + again + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const std::string& n : std::vector<std::string>{"canonical", "mouth_ahh", "smile_left", "order"}) {
    std::string ext = n == "order" ? ".txt" : ".wrl";
    EXPECT_EQ(test::readText(head().dir + "/" + n + ext), test::readText(again + "/" + n + ext)) << n;
  }
}

}  // namespace
}  // namespace iface
