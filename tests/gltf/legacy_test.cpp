// Legacy content through the glTF exporter, each case a hand-written file of the shape real
// legacy heads have: ROUTEs inside a node body (3ds max), Inlined segment files (H-Anim 1.1), a
// placeholder Coordinate replaced by its CoordinateInterpolator (morphing point-cloud heads), a
// CoordinateInterpolator on lines, a misplaced node and a ROUTE inside children [ ]. Expected
// values are worked out by hand from the files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <tiny_gltf.h>

#include <cstring>
#include <filesystem>

#include "exporters/gltf/gltf.h"
#include "support/test_support.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

using ::testing::HasSubstr;

struct Exported {
  std::unique_ptr<Scene> scene;
  DiagnosticSink parse_sink;
  tinygltf::Model model;
  GltfReport report;
  DiagnosticSink sink;
  std::string bytes;
  std::string warnings() const {
    std::string s;
    for (const Diagnostic& d : sink.diagnostics()) s += formatDiagnostic(d) + "\n";
    return s;
  }
};

Exported convertFile(const std::string& path, ParseOptions po = {}) {
  Exported e;
  e.scene = parseVrmlFile(path, po, e.parse_sink);
  EXPECT_FALSE(e.parse_sink.hasErrors()) << e.parse_sink.formatAll();
  EXPECT_TRUE(sceneToGltf(*e.scene, {}, e.bytes, &e.report, e.sink)) << e.sink.formatAll();
  tinygltf::TinyGLTF io;
  std::string err, warn;
  EXPECT_TRUE(io.LoadBinaryFromMemory(&e.model, &err, &warn, reinterpret_cast<const unsigned char*>(e.bytes.data()),
                                      static_cast<unsigned>(e.bytes.size())))
      << err;
  if (const char* dir = std::getenv("IFACE_GLTF_TEST_OUT")) {
    static int counter = 0;
    test::writeText(std::string(dir) + "/legacy" + std::to_string(counter++) + ".glb", e.bytes);
  }
  return e;
}

std::vector<float> floats(const tinygltf::Model& m, int accessor) {
  const auto& a = m.accessors[static_cast<std::size_t>(accessor)];
  const auto& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  const auto& b = m.buffers[static_cast<std::size_t>(v.buffer)];
  std::size_t comps = a.type == TINYGLTF_TYPE_SCALAR ? 1 : a.type == TINYGLTF_TYPE_VEC2 ? 2 : a.type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
  std::vector<float> out(a.count * comps);
  std::memcpy(out.data(), b.data.data() + v.byteOffset + a.byteOffset, out.size() * sizeof(float));
  return out;
}

class Legacy : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::tempDir("gltf_legacy"); }
  std::string write(const std::string& name, const std::string& body) {
    std::string path = dir_ + "/" + name;
    test::writeText(path, "#VRML V2.0 utf8\n" + body);
    return path;
  }
  std::string dir_;
};

// The 3ds max exporter's shape: every ROUTE inside the root Transform's body, after its fields.
TEST_F(Legacy, RoutesInsideANodeBodyAnimate) {
  auto e = convertFile(write("max.wrl",
                             "DEF Root Transform {\n"
                             "  children [\n"
                             "    DEF Box01 Transform { children Shape { geometry Box {} } }\n"
                             "    DEF Timer TimeSensor { cycleInterval 2 loop TRUE }\n"
                             "    DEF Box01-POS PositionInterpolator { key [0 0.5 1] keyValue [0 0 0, 0 3 0, 0 0 0] }\n"
                             "  ]\n"
                             "  ROUTE Timer.fraction_changed TO Box01-POS.set_fraction\n"
                             "  ROUTE Box01-POS.value_changed TO Box01.set_translation\n"
                             "}\n"));
  ASSERT_EQ(e.model.animations.size(), 1u) << e.warnings();
  const auto& anim = e.model.animations[0];
  ASSERT_EQ(anim.channels.size(), 1u);
  EXPECT_EQ(anim.channels[0].target_path, "translation");
  EXPECT_EQ(e.model.nodes[static_cast<std::size_t>(anim.channels[0].target_node)].name, "Box01");
  const auto& sampler = anim.samplers[static_cast<std::size_t>(anim.channels[0].sampler)];
  // Key times are the key fractions times the 2 s cycle; values are the keyValues.
  EXPECT_THAT(floats(e.model, sampler.input), ::testing::ElementsAre(0.0f, 1.0f, 2.0f));
  EXPECT_THAT(floats(e.model, sampler.output), ::testing::ElementsAre(0, 0, 0, 0, 3, 0, 0, 0, 0));
  EXPECT_THAT(e.warnings(), ::testing::Not(HasSubstr("ROUTE Timer")));
}

// H-Anim 1.1 bodies: segments in their own files, Inlined. --inline makes them meshes.
TEST_F(Legacy, InlinedSegmentsBecomeMeshes) {
  std::filesystem::create_directories(dir_ + "/parts");
  write("parts/arm.wrl",
        "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 2 0 0, 0 5 0] } coordIndex [0 1 2 -1] } }\n");
  std::string body = write("body.wrl", "DEF l_arm Transform { translation 1 0 0 children Inline { url \"parts/arm.wrl\" } }\n");
  ParseOptions po;
  po.load_inlines = true;
  auto e = convertFile(body, po);
  ASSERT_EQ(e.model.meshes.size(), 1u) << e.warnings();
  const auto& prim = e.model.meshes[0].primitives[0];
  std::vector<float> pos = floats(e.model, prim.attributes.at("POSITION"));
  ASSERT_EQ(pos.size(), 9u);
  // The three points of arm.wrl, in its own coordinates (the Transform stays a node above).
  std::multiset<std::vector<float>> got;
  for (std::size_t i = 0; i < 9; i += 3) got.insert({pos[i], pos[i + 1], pos[i + 2]});
  EXPECT_EQ(got, (std::multiset<std::vector<float>>{{0, 0, 0}, {2, 0, 0}, {0, 5, 0}}));
  // Without --inline: no mesh, and the warning says how to get one.
  auto plain = convertFile(body);
  EXPECT_EQ(plain.model.meshes.size(), 0u);
  EXPECT_THAT(plain.warnings(), HasSubstr("--inline"));
}

// A morphing head whose Coordinate is a one-point placeholder: the interpolator's 2 keys of 3
// points replace it, so the first key is the base mesh and the targets are offsets from it.
TEST_F(Legacy, PlaceholderCoordinateTakesTheFirstKey) {
  auto e = convertFile(write("morph.wrl",
                             "Shape { geometry IndexedFaceSet { coord DEF C Coordinate { point [0 0 0] } coordIndex [0 1 2 -1] } }\n"
                             "DEF T TimeSensor { cycleInterval 1 loop TRUE }\n"
                             "DEF CI CoordinateInterpolator { key [0 1]\n"
                             "  keyValue [0 0 0, 1 0 0, 0 1 0,   0 0 1, 1 0 1, 0 1 2] }\n"
                             "ROUTE T.fraction_changed TO CI.set_fraction\n"
                             "ROUTE CI.value_changed TO C.set_point\n"));
  ASSERT_EQ(e.model.meshes.size(), 1u) << e.warnings();
  const auto& prim = e.model.meshes[0].primitives[0];
  std::vector<float> pos = floats(e.model, prim.attributes.at("POSITION"));
  ASSERT_EQ(pos.size(), 9u) << "the base mesh has the interpolator's 3 points, not the placeholder's 1";
  ASSERT_EQ(prim.targets.size(), 2u);
  std::vector<float> d0 = floats(e.model, prim.targets[0].at("POSITION"));
  std::vector<float> d1 = floats(e.model, prim.targets[1].at("POSITION"));
  // Key 0 is the base: zero offsets. Key 1 moves every point +1 in z, the third +2.
  for (float v : d0) EXPECT_EQ(v, 0.0f);
  float zsum = 0;
  for (std::size_t i = 0; i < d1.size(); i += 3) {
    EXPECT_EQ(d1[i], 0.0f);
    EXPECT_EQ(d1[i + 1], 0.0f);
    zsum += d1[i + 2];
    // The offset belongs to the vertex it moves: the point (0 1 0) goes up 2, the others 1.
    EXPECT_EQ(d1[i + 2], pos[i + 1] == 1.0f ? 2.0f : 1.0f);
  }
  EXPECT_EQ(zsum, 4.0f);
  EXPECT_EQ(e.report.channels, 1u);
  EXPECT_THAT(e.warnings(), HasSubstr("its first key is the base mesh"));
}

// A CoordinateInterpolator moving a polyline: one morph target per key, point offsets.
TEST_F(Legacy, CoordinateInterpolatorOnLines) {
  auto e = convertFile(write("lines.wrl",
                             "Shape { geometry IndexedLineSet { coord DEF L Coordinate { point [0 0 0, 1 0 0] } coordIndex [0 1] } }\n"
                             "DEF T TimeSensor { cycleInterval 4 }\n"
                             "DEF CI CoordinateInterpolator { key [0 1] keyValue [0 0 0, 1 0 0,  0 2 0, 1 2 0] }\n"
                             "ROUTE T.fraction_changed TO CI.set_fraction\n"
                             "ROUTE CI.value_changed TO L.set_point\n"));
  ASSERT_EQ(e.model.meshes.size(), 1u) << e.warnings();
  const auto& prim = e.model.meshes[0].primitives[0];
  EXPECT_EQ(prim.mode, TINYGLTF_MODE_LINE);
  ASSERT_EQ(prim.targets.size(), 2u) << e.warnings();
  EXPECT_THAT(floats(e.model, prim.targets[0].at("POSITION")), ::testing::ElementsAre(0, 0, 0, 0, 0, 0));
  EXPECT_THAT(floats(e.model, prim.targets[1].at("POSITION")), ::testing::ElementsAre(0, 2, 0, 0, 2, 0));
  EXPECT_EQ(prim.targets[0].count("NORMAL"), 0u) << "lines have no normals to move";
  ASSERT_EQ(e.model.animations.size(), 1u);
  EXPECT_EQ(e.model.animations[0].channels[0].target_path, "weights");
}

// One AudioClip among a Group's children (it belongs in a Sound's source): a lenient read leaves
// it out with a warning and converts the rest; a strict one refuses the file.
TEST_F(Legacy, MisplacedNodeIsLeftOutNotFatal) {
  std::string path = write("audio.wrl",
                           "Group { children [\n"
                           "  AudioClip { url \"hello.wav\" }\n"
                           "  Shape { geometry Box {} }\n"
                           "] }\n");
  DiagnosticSink strict;
  parseVrmlFile(path, {}, strict);
  EXPECT_EQ(strict.errorCount(), 1u) << strict.formatAll();
  ParseOptions po;
  po.lenient = true;
  auto e = convertFile(path, po);
  EXPECT_EQ(e.model.meshes.size(), 1u);
  ASSERT_EQ(e.scene->dropped.size(), 1u);
  EXPECT_EQ(e.scene->dropped[0].name, "AudioClip");
  EXPECT_EQ(e.scene->dropped[0].loc.line, 3u);
  EXPECT_EQ(e.scene->dropped[0].loc.col, 3u);
}

// A ROUTE written inside children [ ]: one error saying where it goes (strict), or read as if
// written after the ']' (lenient), which then animates.
TEST_F(Legacy, RouteInsideChildrenList) {
  std::string path = write("inlist.wrl",
                           "DEF G Transform { children [\n"
                           "  DEF T TimeSensor { cycleInterval 1 }\n"
                           "  DEF P PositionInterpolator { key [0 1] keyValue [0 0 0, 5 0 0] }\n"
                           "  Shape { geometry Box {} }\n"
                           "  ROUTE T.fraction_changed TO P.set_fraction\n"
                           "  ROUTE P.value_changed TO G.set_translation\n"
                           "] }\n");
  DiagnosticSink strict;
  parseVrmlFile(path, {}, strict);
  ASSERT_EQ(strict.errorCount(), 2u) << strict.formatAll();
  for (const Diagnostic& d : strict.diagnostics()) {
    EXPECT_THAT(d.message, HasSubstr("move it after `]`"));
    EXPECT_EQ(d.loc.col, 3u);
  }
  EXPECT_EQ(strict.diagnostics()[0].loc.line, 6u);
  EXPECT_EQ(strict.diagnostics()[1].loc.line, 7u);
  ParseOptions po;
  po.lenient = true;
  auto e = convertFile(path, po);
  ASSERT_EQ(e.model.animations.size(), 1u) << e.warnings();
  EXPECT_THAT(floats(e.model, e.model.animations[0].samplers[0].output), ::testing::ElementsAre(0, 0, 0, 5, 0, 0));
}

}  // namespace
}  // namespace iface
