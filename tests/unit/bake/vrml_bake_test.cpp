// The VRML97 bake on a face small enough to work out by hand: one triangle with explicit normals
// whose third corner an expression lifts, and a Transform another expression turns.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "exporters/vrml/bake.h"
#include "exporters/vrml/writer.h"
#include "iface/rig/rig.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

// z: the third corner's height; angle: the Transform's rotation about Z (radians, as text).
std::string face(const std::string& z, const std::string& angle) {
  return "#VRML V2.0 utf8\n"
         "DEF Head Transform { rotation 0 0 1 " + angle + " children [\n"
         "  Shape { geometry IndexedFaceSet {\n"
         "    coord DEF Mesh Coordinate { point [ 0 0 0, 1 0 0, 0 1 " + z + " ] }\n"
         "    normal DEF Normals Normal { vector [ 0 0 1 ] } normalIndex [ 0 0 0 -1 ]\n"
         "    coordIndex [ 0 1 2 -1 ] } }\n"
         "] }\n";
}

struct Baked {
  std::vector<test::Parsed> keep;
  std::unique_ptr<FaceRig> rig;
  std::unique_ptr<Scene> scene;
  VrmlBakeReport report;
  DiagnosticSink sink;
  const Node* def(const std::string& name) const {
    for (const Statement& st : scene->root.statements)
      if (st.kind == Statement::Kind::kNode && st.node->def_name == name) return st.node;
    return nullptr;
  }
};

// Three frames at 10 fps: lift 0, 1, 0.5 and turn 0, 0, 1.
std::unique_ptr<Baked> bake(bool loop) {
  auto b = std::make_unique<Baked>();
  b->keep.push_back(test::parse(face("0", "0"), {}, "canonical.wrl"));
  b->keep.push_back(test::parse(face("1", "0"), {}, "lift.wrl"));
  b->keep.push_back(test::parse(face("0", "1.5707963"), {}, "turn.wrl"));
  b->rig = FaceRig::extract(*b->keep[0].scene, {"lift", "turn"}, {b->keep[1].scene.get(), b->keep[2].scene.get()},
                            ExtractOptions{}, b->sink);
  EXPECT_TRUE(b->rig) << b->sink.formatAll();
  if (!b->rig) return b;
  anim::WeightTimeline tl;
  tl.names = {"lift", "turn"};
  tl.fps = 10;
  tl.frames = 3;
  tl.weights = {0, 0, 1, 0, 0.5f, 1};
  VrmlBakeOptions o;
  o.loop = loop;
  b->scene = bakeToVrml(*b->rig, tl, o, &b->report, b->sink);
  EXPECT_TRUE(b->scene) << b->sink.formatAll();
  return b;
}

std::vector<float> floats(const Node* n, const char* field) { return n ? n->value(field).floats() : std::vector<float>{}; }

TEST(VrmlBake, InterpolatorsByHand) {
  auto b = bake(true);
  ASSERT_TRUE(b->scene);
  EXPECT_EQ(b->report.frames, 3u);
  // 3 frames at 10 fps: one cycle of 0.2 s, keys at fractions 0, 0.5, 1.
  const Node* clock = b->def("IFACE_Clock");
  ASSERT_TRUE(clock);
  EXPECT_NEAR(clock->value("cycleInterval").asTime(), 0.2, 1e-12);
  EXPECT_TRUE(clock->value("loop").asBool());
  EXPECT_EQ(b->def("IFACE_Touch"), nullptr);

  // The points: the lift has a corner at frame 1, so all three keys stay.
  const Node* ci = b->def("IFACE_Mesh_anim");
  ASSERT_TRUE(ci) << writeVrml(*b->scene);
  EXPECT_EQ(floats(ci, "key"), (std::vector<float>{0, 0.5f, 1}));
  EXPECT_EQ(floats(ci, "keyValue"), (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0,  //
                                                        0, 0, 0, 1, 0, 0, 0, 1, 1,  //
                                                        0, 0, 0, 1, 0, 0, 0, 1, 0.5f}));
  // The explicit normal follows: the face normal of (1,0,0) x (0,1,z) = (0, -z, 1) / |.|.
  const Node* ni = b->def("IFACE_Normals_anim");
  ASSERT_TRUE(ni) << writeVrml(*b->scene);
  auto nv = floats(ni, "keyValue");
  ASSERT_EQ(nv.size(), 9u);
  const double r2 = 1 / std::sqrt(2.0), r5 = 1 / std::sqrt(1.25);
  std::vector<double> want = {0, 0, 1, 0, -r2, r2, 0, -0.5 * r5, r5};
  for (std::size_t i = 0; i < 9; ++i) EXPECT_NEAR(nv[i], want[i], 1e-6) << i;

  // The turn: 0 until frame 1, then 90 degrees about Z at frame 2.
  const Node* oi = b->def("IFACE_Head_rotation");
  ASSERT_TRUE(oi) << writeVrml(*b->scene);
  EXPECT_EQ(floats(oi, "key"), (std::vector<float>{0, 0.5f, 1}));
  auto rv = floats(oi, "keyValue");
  ASSERT_EQ(rv.size(), 12u);
  EXPECT_NEAR(rv[7], 0, 1e-6);  // no rotation at frame 1
  EXPECT_NEAR(rv[10], 1, 1e-6);
  EXPECT_NEAR(rv[11], 1.5707963, 1e-6);

  // The ROUTEs: clock -> each interpolator -> its target.
  std::vector<std::string> routes;
  for (const Statement& st : b->scene->root.statements)
    if (st.kind == Statement::Kind::kRoute)
      routes.push_back(st.route->from_node + "." + st.route->from_event + " " + st.route->to_node + "." + st.route->to_event);
  EXPECT_THAT(routes, ::testing::IsSupersetOf({"IFACE_Clock.fraction_changed IFACE_Mesh_anim.set_fraction",
                                               "IFACE_Mesh_anim.value_changed Mesh.set_point",
                                               "IFACE_Normals_anim.value_changed Normals.set_vector",
                                               "IFACE_Head_rotation.value_changed Head.set_rotation"}));
}

TEST(VrmlBake, WithoutLoopAClickStartsIt) {
  auto b = bake(false);
  ASSERT_TRUE(b->scene);
  EXPECT_FALSE(b->def("IFACE_Clock")->value("loop").asBool());
  std::string text = writeVrml(*b->scene);
  EXPECT_THAT(text, ::testing::HasSubstr("ROUTE IFACE_Touch.touchTime TO IFACE_Clock.set_startTime"));
  // And the file reads back without a diagnostic.
  auto again = test::parse(text);
  EXPECT_FALSE(again.sink.hasErrors()) << again.all();
  EXPECT_EQ(again.sink.diagnostics().size(), 0u) << again.all();
}

}  // namespace
}  // namespace iface
