// The VRML97 bake on a face small enough to work out by hand: one triangle with explicit normals
// whose third corner an expression lifts, and a Transform another expression turns.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "exporters/vrml/bake.h"
#include "exporters/vrml/writer.h"
#include "iface/geom/mesh.h"
#include "iface/rig/rig.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

// z: the third corner's height; angle: the Transform's rotation about Z (radians, as text).
std::string face(const std::string& z, const std::string& angle, const std::string& center = "0 0 0") {
  return "#VRML V2.0 utf8\n"
         "DEF Head Transform { center " + center + " rotation 0 0 1 " + angle + " children [\n"
         "  Shape { geometry IndexedFaceSet {\n"
         "    coord DEF Mesh Coordinate { point [ 0 0 0, 1 0 0, 0 1 " + z + " ] }\n"
         "    normal DEF Normals Normal { vector [ 0 0 1 ] } normalIndex [ 0 0 0 -1 ]\n"
         "    coordIndex [ 0 1 2 -1 ] } }\n"
         "] }\n";
}

// The root node DEF'd `name`, or nullptr.
const Node* defIn(const Scene& s, const std::string& name) {
  for (const Statement& st : s.root.statements)
    if (st.kind == Statement::Kind::kNode && st.node->def_name == name) return st.node;
  return nullptr;
}

struct Baked {
  std::vector<test::Parsed> keep;
  std::unique_ptr<FaceRig> rig;
  std::unique_ptr<Scene> scene;
  VrmlBakeReport report;
  DiagnosticSink sink;
  const Node* def(const std::string& name) const { return defIn(*scene, name); }
};

// The rig of the face (canonical, lift, turn), the Transform's centre at `center`.
std::unique_ptr<FaceRig> rigOf(std::vector<test::Parsed>& keep, DiagnosticSink& sink, const std::string& center = "0 0 0") {
  keep.push_back(test::parse(face("0", "0", center), {}, "canonical.wrl"));
  keep.push_back(test::parse(face("1", "0", center), {}, "lift.wrl"));
  keep.push_back(test::parse(face("0", "1.5707963", center), {}, "turn.wrl"));
  auto rig = FaceRig::extract(*keep[0].scene, {"lift", "turn"}, {keep[1].scene.get(), keep[2].scene.get()},
                              ExtractOptions{}, sink);
  EXPECT_TRUE(rig) << sink.formatAll();
  return rig;
}

// Three frames at 10 fps: lift 0, 1, 0.5 and turn 0, 0, 1.
anim::WeightTimeline timeline() {
  anim::WeightTimeline tl;
  tl.names = {"lift", "turn"};
  tl.fps = 10;
  tl.frames = 3;
  tl.weights = {0, 0, 1, 0, 0.5f, 1};
  return tl;
}

std::unique_ptr<Baked> bake(bool loop) {
  auto b = std::make_unique<Baked>();
  b->rig = rigOf(b->keep, b->sink);
  if (!b->rig) return b;
  anim::WeightTimeline tl = timeline();
  VrmlBakeOptions o;
  o.loop = loop;
  b->scene = bakeToVrml(*b->rig, tl, o, &b->report, b->sink);
  EXPECT_TRUE(b->scene) << b->sink.formatAll();
  return b;
}

std::vector<float> floats(const Node* n, const char* field) { return n ? n->value(field).floats() : std::vector<float>{}; }

// The scene's ROUTEs as "FROM.event TO.event".
std::vector<std::string> routesOf(const Scene& s) {
  std::vector<std::string> routes;
  for (const Statement& st : s.root.statements)
    if (st.kind == Statement::Kind::kRoute)
      routes.push_back(st.route->from_node + "." + st.route->from_event + " " + st.route->to_node + "." + st.route->to_event);
  return routes;
}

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
  // Started at load by a world-enclosing ProximitySensor (clause 6.38), inactive before that: its
  // stopTime (1 s after 1970) is after its startTime (0) and long past (clause 6.50).
  EXPECT_EQ(clock->value("startTime").asTime(), 0.0);
  EXPECT_EQ(clock->value("stopTime").asTime(), 1.0);
  const Node* start = b->def("IFACE_Start");
  ASSERT_TRUE(start);
  EXPECT_EQ(start->type->name, "ProximitySensor");
  EXPECT_EQ(floats(start, "size"), (std::vector<float>{1e9f, 1e9f, 1e9f}));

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
  // Reported as one whole mesh (a face set with normals of its own is not split), its normals at
  // the points' three keys.
  ASSERT_EQ(b->report.parts.size(), 1u);
  EXPECT_TRUE(b->report.parts[0].whole);
  EXPECT_EQ(b->report.parts[0].points, 3u);
  EXPECT_EQ(b->report.parts[0].keys, 3u);
  EXPECT_EQ(b->report.parts[0].normal_keys, 3u);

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
  const std::vector<std::string> routes = routesOf(*b->scene);
  EXPECT_THAT(routes, ::testing::IsSupersetOf({"IFACE_Clock.fraction_changed IFACE_Mesh_anim.set_fraction",
                                               "IFACE_Mesh_anim.value_changed Mesh.set_point",
                                               "IFACE_Normals_anim.value_changed Normals.set_vector",
                                               "IFACE_Head_rotation.value_changed Head.set_rotation",
                                               "IFACE_Start.enterTime IFACE_Clock.set_startTime"}));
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

// A strip of three unit quads in z = 0 (points 0-3 along y = 0, 4-7 along y = 1); the expression
// lifts point 3 (the strip's far corner) by 1 in z. Worked out by hand: the first quad touches no
// point that moves nor a face that does, so it is the still part (no interpolator, normals
// (0, 0, 1) fixed); the middle quad moves no point but shares points 2 and 6 with the last, whose
// lift tilts their normals: a part with a NormalInterpolator only; the last quad holds point 3:
// a part with a CoordinateInterpolator. Points 1, 5 (first/middle) and 2, 6 (middle/last) are
// written in both parts that hold them.
std::string strip(const std::string& z3) {
  return "#VRML V2.0 utf8\n"
         "DEF Strip Shape { appearance Appearance { material Material { } } geometry IndexedFaceSet {\n"
         "  coord DEF Mesh Coordinate { point [ 0 0 0, 1 0 0, 2 0 0, 3 0 " + z3 + ", 0 1 0, 1 1 0, 2 1 0, 3 1 0 ] }\n"
         "  coordIndex [ 0 1 5 4 -1 1 2 6 5 -1 2 3 7 6 -1 ] creaseAngle 3 } }\n";
}

// A face of one expression, "lift" (the canonical text and the lifted one), baked at 10 fps with
// the lift's weight at each frame `weights`, its moving meshes written as `parts` asks.
struct LiftBake {
  std::vector<test::Parsed> keep;
  std::unique_ptr<FaceRig> rig;
  std::unique_ptr<Scene> scene;
  VrmlBakeReport report;
  DiagnosticSink sink;
};
std::unique_ptr<LiftBake> bakeLift(const std::string& canonical, const std::string& lifted, const std::vector<float>& weights,
                                   VrmlBakeOptions::MeshParts parts, bool pace = true, bool grid = true) {
  auto b = std::make_unique<LiftBake>();
  b->keep.push_back(test::parse(canonical, {}, "canonical.wrl"));
  b->keep.push_back(test::parse(lifted, {}, "lift.wrl"));
  b->rig = FaceRig::extract(*b->keep[0].scene, {"lift"}, {b->keep[1].scene.get()}, ExtractOptions{}, b->sink);
  EXPECT_TRUE(b->rig) << b->sink.formatAll();
  if (!b->rig) return b;
  anim::WeightTimeline tl;
  tl.names = {"lift"};
  tl.fps = 10;
  tl.frames = weights.size();
  tl.weights = weights;
  VrmlBakeOptions o;
  o.parts = parts;
  o.pace = pace;
  o.grid = grid;
  b->scene = bakeToVrml(*b->rig, tl, o, &b->report, b->sink);
  EXPECT_TRUE(b->scene) << b->sink.formatAll();
  return b;
}

// A lift that eases in, w = (f / 20)^2 over 21 frames, moves one point of the strip along a
// straight line (z from 0 to 1) at a changing speed. Keyed along its path: the CoordinateInterpolator
// holds the two ends (keys 0 and 1), and the pace's ScalarInterpolator, from the clock's fraction
// f / 20, gives each frame its place, which is where z = w: played through both by hand (clause
// 4.6.8's linear interpolation twice), z is within the tolerance of w at every frame. Keyed by the
// clock, the same ease needs more keys.
TEST(VrmlBake, AnEaseIsKeyedAlongItsPath) {
  std::vector<float> w;
  for (int f = 0; f <= 20; ++f) w.push_back((f / 20.0f) * (f / 20.0f));
  auto b = bakeLift(strip("0"), strip("1"), w, VrmlBakeOptions::MeshParts::kWhole);
  ASSERT_TRUE(b->scene);
  const Node* ci = defIn(*b->scene, "IFACE_Mesh_anim");
  const Node* pace = defIn(*b->scene, "IFACE_Mesh_pace");
  ASSERT_TRUE(ci && pace) << writeVrml(*b->scene);
  EXPECT_EQ(floats(ci, "key"), (std::vector<float>{0, 1}));
  const std::vector<float> kv = floats(ci, "keyValue");
  ASSERT_EQ(kv.size(), 48u);
  EXPECT_EQ(kv[11], 0);       // point 3's z at the first key
  EXPECT_EQ(kv[24 + 11], 1);  // and at the last
  const std::vector<std::string> routes = routesOf(*b->scene);
  EXPECT_THAT(routes, ::testing::IsSupersetOf({"IFACE_Clock.fraction_changed IFACE_Mesh_pace.set_fraction",
                                               "IFACE_Mesh_pace.value_changed IFACE_Mesh_anim.set_fraction",
                                               "IFACE_Mesh_anim.value_changed Mesh.set_point"}));
  const double tol = 1e-4 * std::sqrt(11.0);  // the default tolerance of the strip's diagonal (3 x 1 x 1)
  const std::vector<float> pk = floats(pace, "key"), pv = floats(pace, "keyValue");
  ASSERT_EQ(pk.size(), pv.size());
  ASSERT_GE(pk.size(), 2u);
  for (int f = 0; f <= 20; ++f) {
    const float t = f / 20.0f;
    std::size_t j = 1;
    while (j + 1 < pk.size() && pk[j] < t) ++j;
    const double u = pk[j] > pk[j - 1] ? (t - pk[j - 1]) / (pk[j] - pk[j - 1]) : 0;
    const double place = pv[j - 1] + (pv[j] - pv[j - 1]) * u;
    const double z = kv[11] + (kv[24 + 11] - kv[11]) * place;  // the CoordinateInterpolator at that place
    EXPECT_NEAR(z, w[static_cast<std::size_t>(f)], tol) << "frame " << f;
  }
  auto timed = bakeLift(strip("0"), strip("1"), w, VrmlBakeOptions::MeshParts::kWhole, false);
  ASSERT_TRUE(timed->scene);
  EXPECT_FALSE(defIn(*timed->scene, "IFACE_Mesh_pace"));
  EXPECT_GT(floats(defIn(*timed->scene, "IFACE_Mesh_anim"), "key").size(), 4u);
}

TEST(VrmlBake, MovingMeshSplitIntoPartsByHand) {
  // kSplit: so small a mesh is smaller whole (MeshesAreSplitOnlyWhereThePartsAreSmaller).
  auto b = bakeLift(strip("0"), strip("1"), {0, 1, 0.5f}, VrmlBakeOptions::MeshParts::kSplit);
  ASSERT_TRUE(b->scene);
  const Scene* scene = b->scene.get();
  const VrmlBakeReport& report = b->report;
  ASSERT_EQ(report.parts.size(), 3u) << writeVrml(*scene);
  // The parts' face sets, in the order written: the mesh's own (first), then the new Shapes.
  std::vector<const Node*> sets, appearances;
  for (const Statement& st : scene->root.statements)
    if (st.kind == Statement::Kind::kNode && st.node->type->name == "Shape") {
      sets.push_back(st.node->child("geometry"));
      appearances.push_back(st.node->child("appearance"));
    }
  ASSERT_EQ(sets.size(), 3u);
  auto points = [](const Node* ifs) { return ifs->child("coord")->value("point").floats(); };
  EXPECT_EQ(sets[0]->child("coord")->def_name, "Mesh");
  EXPECT_EQ(points(sets[0]), (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));  // points 0 1 4 5
  EXPECT_EQ(sets[0]->value("coordIndex").ints(), (std::vector<std::int32_t>{0, 1, 3, 2, -1}));
  EXPECT_EQ(points(sets[1]), (std::vector<float>{1, 0, 0, 2, 0, 0, 1, 1, 0, 2, 1, 0}));  // points 1 2 5 6
  EXPECT_EQ(points(sets[2]), (std::vector<float>{2, 0, 0, 3, 0, 0, 2, 1, 0, 3, 1, 0}));  // points 2 3 6 7
  EXPECT_EQ(sets[2]->value("coordIndex").ints(), (std::vector<std::int32_t>{0, 1, 3, 2, -1}));
  // Every part shares the mesh's Appearance (written once, then USE'd).
  ASSERT_EQ(appearances.size(), 3u);
  EXPECT_TRUE(appearances[0] && appearances[1] == appearances[0] && appearances[2] == appearances[0]);
  const std::string text = writeVrml(*scene);
  EXPECT_THAT(text, ::testing::HasSubstr("appearance USE " + appearances[0]->def_name));
  // The interpolators and what they drive.
  std::map<std::string, std::string> routes;  // interpolator -> target
  for (const Statement& st : scene->root.statements)
    if (st.kind == Statement::Kind::kRoute && st.route->from_event == "value_changed")
      routes[st.route->from_node] = st.route->to_node + "." + st.route->to_event;
  std::size_t coords = 0, normals = 0;
  for (const auto& [from, to] : routes) {
    coords += to.find(".set_point") != std::string::npos;
    normals += to.find(".set_vector") != std::string::npos;
  }
  EXPECT_EQ(coords, 1u);
  EXPECT_EQ(normals, 2u);
  const Node* ci = nullptr;
  for (const Statement& st : scene->root.statements)
    if (st.kind == Statement::Kind::kNode && st.node->type->name == "CoordinateInterpolator") ci = st.node;
  ASSERT_TRUE(ci);
  EXPECT_EQ(routes[ci->def_name], sets[2]->child("coord")->def_name + ".set_point");
  // Point 3 (the part's second) at 0, 1, 0.5 over the three frames; the others still.
  EXPECT_EQ(ci->value("key").floats(), (std::vector<float>{0, 0.5f, 1}));
  EXPECT_EQ(ci->value("keyValue").floats(), (std::vector<float>{2, 0, 0, 3, 0, 0, 2, 1, 0, 3, 1, 0,  //
                                                                2, 0, 0, 3, 0, 1, 2, 1, 0, 3, 1, 0,  //
                                                                2, 0, 0, 3, 0, 0.5f, 2, 1, 0, 3, 1, 0}));
  // The still part's normals: one per point (creaseAngle 3 smooths everything), (0, 0, 1).
  const Node* n0 = sets[0]->child("normal");
  ASSERT_TRUE(n0);
  EXPECT_EQ(n0->value("vector").floats(), (std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}));
  EXPECT_EQ(routes.count(n0->def_name), 0u);
  // At frame 1 the last quad is lifted at point 3: its normal is (a x b) of the edges from
  // point 2, (1, 0, 1) and (0, 1, 0) -> (-1, 0, 1) / sqrt 2 (Newell's normal of the planar-ish
  // quad 2 3 7 6 with z = 0, 1, 0, 0 is (-1, 1, 2)/sqrt 6 by hand: x: sum (y_i - y_j)(z_i + z_j)
  // = (0-0)(0+1) + (0-1)(1+0) + (1-1)(0+0) + (1-0)(0+0) = -1; y: sum (z_i - z_j)(x_i + x_j) =
  // (0-1)(2+3) + (1-0)(3+3) + (0-0)(3+2) + (0-0)(2+2) = 1; z: sum (x_i - x_j)(y_i + y_j) =
  // (2-3)(0+0) + (3-3)(0+1) + (3-2)(1+1) + (2-2)(1+0) = 2). Point 7 touches that face only.
  const Node* n2 = sets[2]->child("normal");
  ASSERT_TRUE(n2);
  const Node* ni = nullptr;
  for (const Statement& st : scene->root.statements)
    if (st.kind == Statement::Kind::kNode && st.node->type->name == "NormalInterpolator" &&
        routes[st.node->def_name] == n2->def_name + ".set_vector")
      ni = st.node;
  ASSERT_TRUE(ni);
  const auto& ki = ni->value("key").floats();
  ASSERT_EQ(ki.size(), 3u);
  const auto& nv = ni->value("keyValue").floats();
  const auto& idx = sets[2]->value("normalIndex").ints();  // corners 2 3 7 6
  ASSERT_EQ(idx.size(), 5u);
  const std::size_t per_key = nv.size() / 3;
  const auto k7 = static_cast<std::size_t>(idx[2]);
  const double r6 = 1 / std::sqrt(6.0);
  EXPECT_NEAR(nv[per_key + 3 * k7], -r6, 0.0006);
  EXPECT_NEAR(nv[per_key + 3 * k7 + 1], r6, 0.0006);
  EXPECT_NEAR(nv[per_key + 3 * k7 + 2], 2 * r6, 0.0006);
}

// The strip again, at points of five decimals: x = 0.11111 + q, y = 0.22222 + row, z = 0.33333
// (point 3: z3). Its diagonal is sqrt(3^2 + 1^2) = 3.16228, so the default tolerance is 0.000316228
// scene units, and the grid's step, whose rounding (half a step) is a tenth of that, is
// 0.0000632456. The box's centre (1.61111, 0.72222, 0.33333) is (25473.98, 11419.33, 5270.43)
// steps: (25474, 11419, 5270) on the grid.
std::string fineStrip(const std::string& z3) {
  return "#VRML V2.0 utf8\n"
         "DEF Strip Shape { appearance Appearance { material Material { } } geometry IndexedFaceSet {\n"
         "  coord DEF Mesh Coordinate { point [ 0.11111 0.22222 0.33333, 1.11111 0.22222 0.33333, 2.11111 0.22222 0.33333,\n"
         "    3.11111 0.22222 " + z3 + ", 0.11111 1.22222 0.33333, 1.11111 1.22222 0.33333, 2.11111 1.22222 0.33333,\n"
         "    3.11111 1.22222 0.33333 ] }\n"
         "  coordIndex [ 0 1 5 4 -1 1 2 6 5 -1 2 3 7 6 -1 ] creaseAngle 3 } }\n";
}

// On its grid the strip's points are whole numbers of steps from the centre, under a Transform of
// that translation and scale (clause 6.52: P' = T S P): x = 3.11111 is 49190.7 steps, written
// 49191 - 25474 = 23717; y = 0.22222 is 3513.6 steps, 3514 - 11419 = -7905; the lift of point 3 to
// z = 0.83333 (13176.2 steps) is 13176 - 5270 = 7906, half of it (0.58333, 9223.3) 3953. Written
// so, the file is shorter than with decimals; with grid off it has the decimals and no Transform.
TEST(VrmlBake, PointsAreWrittenOnTheirGrid) {
  auto b = bakeLift(fineStrip("0.33333"), fineStrip("0.83333"), {0, 1, 0.5f}, VrmlBakeOptions::MeshParts::kSmaller);
  ASSERT_TRUE(b->scene);
  const Node* grid = defIn(*b->scene, "IFACE_Mesh_grid");
  ASSERT_TRUE(grid) << writeVrml(*b->scene);
  EXPECT_EQ(grid->type->name, "Transform");
  const std::vector<float> t = floats(grid, "translation"), sc = floats(grid, "scale");
  ASSERT_EQ(t.size(), 3u);
  const double step = 0.2e-4 * std::sqrt(10.0);
  EXPECT_NEAR(t[0], 25474 * step, 1e-6);
  EXPECT_NEAR(t[1], 11419 * step, 1e-6);
  EXPECT_NEAR(t[2], 5270 * step, 1e-6);
  ASSERT_EQ(sc.size(), 3u);
  for (float x : sc) EXPECT_NEAR(x, step, 1e-11);
  // The strip's Shape is the Transform's one child.
  const auto& children = grid->value("children").nodes();
  ASSERT_EQ(children.size(), 1u);
  EXPECT_EQ(children[0]->def_name, "Strip");
  // The still points: x = -23717, -7906, 7906, 23717 steps; y = -7905, 7906; z = 0.
  const std::vector<float> still = floats(children[0]->child("geometry")->child("coord"), "point");
  EXPECT_EQ(still, (std::vector<float>{-23717, -7905, 0, -7906, -7905, 0, 7906, -7905, 0, 23717, -7905, 0,  //
                                       -23717, 7906, 0, -7906, 7906, 0, 7906, 7906, 0, 23717, 7906, 0}));
  // The lift, keyed whole (so small a mesh is smaller whole): point 3's z at the three frames
  // (weights 0, 1, 0.5) is 0, 7906 and 3953 steps.
  const Node* ci = defIn(*b->scene, "IFACE_Mesh_anim");
  ASSERT_TRUE(ci);
  const std::vector<float> kv = floats(ci, "keyValue");
  ASSERT_EQ(kv.size(), 72u);
  EXPECT_EQ(kv[11], 0);
  EXPECT_EQ(kv[24 + 11], 7906);
  EXPECT_EQ(kv[48 + 11], 3953);
  for (float v : kv) EXPECT_EQ(v, std::nearbyint(v));
  // Decimals instead: no Transform, the points in scene units, and a longer file.
  auto d = bakeLift(fineStrip("0.33333"), fineStrip("0.83333"), {0, 1, 0.5f}, VrmlBakeOptions::MeshParts::kSmaller, true, false);
  ASSERT_TRUE(d->scene);
  EXPECT_FALSE(defIn(*d->scene, "IFACE_Mesh_grid"));
  const std::vector<float> dkv = floats(defIn(*d->scene, "IFACE_Mesh_anim"), "keyValue");
  ASSERT_EQ(dkv.size(), 72u);
  EXPECT_FLOAT_EQ(dkv[9], 3.11111f);
  EXPECT_FLOAT_EQ(dkv[24 + 11], 0.83333f);
  EXPECT_FLOAT_EQ(dkv[48 + 11], 0.58333f);
  EXPECT_LT(writeVrml(*b->scene).size(), writeVrml(*d->scene).size());
  // A strip of round numbers is shorter as decimals ("1 0 0"): no grid (MovingMeshSplitIntoPartsByHand).
  auto r = bakeLift(strip("0"), strip("1"), {0, 1, 0.5f}, VrmlBakeOptions::MeshParts::kSmaller);
  ASSERT_TRUE(r->scene);
  EXPECT_FALSE(defIn(*r->scene, "IFACE_Mesh_grid"));
}

// The strip, with its middle quad tilted: points 2 and 6 at z = 0.05 (and 3, 7 with them). The
// lift moves point 3 up by 1; the middle quad touches the last, so it joins it in the moving part
// and the first quad is the still part. Their seam is points 1 and 5, whose faces are the first
// quad (Newell's vector (0, 0, 2)) and the middle one: by hand, edges 1-2, 2-6, 6-5, 5-1 give
// x: sum (y_i - y_j)(z_i + z_j) = 0 + (0 - 1)(0.05 + 0.05) + 0 + 0 = -0.1, y: sum (z_i - z_j)(x_i
// + x_j) = (0 - 0.05)(1 + 2) + 0 + (0.05 - 0)(2 + 1) + 0 = 0, z: sum (x_i - x_j)(y_i + y_j) = 0 +
// 0 + (2 - 1)(1 + 1) + 0 = 2, so (-0.1, 0, 2): the unit (-0.04994, 0, 0.99875), 2.86 degrees
// from +Z. Both quads' sum (-0.1, 0, 4) is 1.43 degrees from +Z, so the seam bends the shading by
// 1.43 degrees (under the 5 degrees that would move the first quad into the moving part too).
std::string bentStrip(const std::string& z3, const std::string& tilt = "0.05") {
  return "#VRML V2.0 utf8\n"
         "DEF Strip Shape { appearance Appearance { material Material { } } geometry IndexedFaceSet {\n"
         "  coord DEF Mesh Coordinate { point [ 0 0 0, 1 0 0, 2 0 " + tilt + ", 3 0 " + z3 + ", 0 1 0, 1 1 0, 2 1 " + tilt +
         ", 3 1 " + tilt + " ] }\n"
         "  coordIndex [ 0 1 5 4 -1 1 2 6 5 -1 2 3 7 6 -1 ] creaseAngle 3 } }\n";
}

// The shared form: the still part (the first quad) with normals of its own, the moving part (the
// other two) with the browser's: no Normal node, the mesh's creaseAngle, no NormalInterpolator.
// The still part's corners at the seam points 1 and 5 have the moving quad's normal, written to
// three places (-0.050, 0, 0.999), so the shading does not step there; its corners at 0 and 4
// have their own quad's, (0, 0, 1).
TEST(VrmlBake, SharedFormGivesTheMovingPartTheBrowsersNormals) {
  auto b = bakeLift(bentStrip("0.05"), bentStrip("1.05"), {0, 1, 0.5f}, VrmlBakeOptions::MeshParts::kShared);
  ASSERT_TRUE(b->scene);
  const std::string text = writeVrml(*b->scene);
  ASSERT_EQ(b->report.parts.size(), 2u) << text;
  EXPECT_FALSE(b->report.parts[0].browser_normals);
  EXPECT_TRUE(b->report.parts[1].browser_normals);
  EXPECT_EQ(b->report.parts[1].points, 6u);
  std::vector<const Node*> sets;
  for (const Statement& st : b->scene->root.statements)
    if (st.kind == Statement::Kind::kNode && st.node->type->name == "Shape") sets.push_back(st.node->child("geometry"));
  ASSERT_EQ(sets.size(), 2u) << text;
  // The still part: points 0 1 4 5, its one quad, a Normal per distinct corner normal.
  EXPECT_EQ(sets[0]->child("coord")->value("point").floats(), (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
  const Node* n0 = sets[0]->child("normal");
  ASSERT_TRUE(n0);
  const std::vector<float>& nv = n0->value("vector").floats();
  const std::vector<std::int32_t>& ni = sets[0]->value("normalIndex").ints();
  ASSERT_EQ(ni.size(), 5u);  // corners 0 1 5 4, -1
  auto normalAt = [&](std::size_t corner) {
    const auto k = static_cast<std::size_t>(ni[corner]);
    return std::vector<float>{nv[3 * k], nv[3 * k + 1], nv[3 * k + 2]};
  };
  EXPECT_EQ(normalAt(0), (std::vector<float>{0, 0, 1}));
  EXPECT_EQ(normalAt(3), (std::vector<float>{0, 0, 1}));
  EXPECT_EQ(normalAt(1), (std::vector<float>{-0.05f, 0, 0.999f}));
  EXPECT_EQ(normalAt(2), (std::vector<float>{-0.05f, 0, 0.999f}));
  // The moving part: points 1 2 3 5 6 7, no normals, the mesh's creaseAngle.
  EXPECT_EQ(sets[1]->child("coord")->value("point").floats(),
            (std::vector<float>{1, 0, 0, 2, 0, 0.05f, 3, 0, 0.05f, 1, 1, 0, 2, 1, 0.05f, 3, 1, 0.05f}));
  EXPECT_FALSE(sets[1]->child("normal"));
  EXPECT_EQ(sets[1]->value("creaseAngle").asFloat(), 3.0f);
  EXPECT_EQ(text.find("NormalInterpolator"), std::string::npos);
  const std::vector<std::string> routes = routesOf(*b->scene);
  EXPECT_THAT(routes, ::testing::Contains("IFACE_Mesh_anim1.value_changed " + sets[1]->child("coord")->def_name + ".set_point"));
  // Tilted ten times as much (z = 0.5: the middle quad's Newell vector (-1, 0, 2), 26.6 degrees
  // from +Z; both quads' (-1, 0, 4), 14.0), the seam would bend the shading by 12.5 degrees: the
  // first quad joins the moving part, which is then the whole strip, without normals of its own.
  auto steep = bakeLift(bentStrip("0.5", "0.5"), bentStrip("1.5", "0.5"), {0, 1, 0.5f}, VrmlBakeOptions::MeshParts::kShared);
  ASSERT_TRUE(steep->scene);
  ASSERT_EQ(steep->report.parts.size(), 1u) << writeVrml(*steep->scene);
  EXPECT_TRUE(steep->report.parts[0].browser_normals);
  EXPECT_EQ(steep->report.parts[0].points, 8u);
  EXPECT_EQ(writeVrml(*steep->scene).find("Normal"), std::string::npos);
}

// A point the rig moves but the animation never takes further than the tolerance allows (the
// strip's tolerance is 1e-4 x sqrt(11) = 0.000332 scene units; the lift at weight 0.0002 moves
// point 3 by 0.0002) is written still: no interpolator, every face in the still part. At weight
// 0.01 (0.01 scene units) it moves: the last quad's part gets the CoordinateInterpolator.
TEST(VrmlBake, APointTheAnimationBarelyMovesIsWrittenStill) {
  auto b = bakeLift(strip("0"), strip("1"), {0, 0.0002f, 0}, VrmlBakeOptions::MeshParts::kSplit);
  ASSERT_TRUE(b->scene);
  const std::string text = writeVrml(*b->scene);
  EXPECT_EQ(text.find("CoordinateInterpolator"), std::string::npos) << text;
  ASSERT_EQ(b->report.parts.size(), 1u);
  EXPECT_EQ(b->report.parts[0].keys, 0u);
  EXPECT_EQ(b->report.parts[0].points, 8u);
  auto m = bakeLift(strip("0"), strip("1"), {0, 0.01f, 0}, VrmlBakeOptions::MeshParts::kSplit);
  ASSERT_TRUE(m->scene);
  EXPECT_NE(writeVrml(*m->scene).find("CoordinateInterpolator"), std::string::npos);
}

// The strip of MovingMeshSplitIntoPartsByHand with texture coordinates of its own per corner
// (texCoordIndex, as a FaceGen head's seams have): corner c of quad q at (q + 0.1 c, 0.5).
std::string texturedStrip(const std::string& z3) {
  std::string uv, ti;
  for (int q = 0; q < 3; ++q) {
    for (int c = 0; c < 4; ++c) {
      uv += std::to_string(q + 0.1 * c) + " 0.5, ";
      ti += std::to_string(4 * q + c) + " ";
    }
    ti += "-1 ";
  }
  std::string s = strip(z3);
  const std::string at = "creaseAngle 3";
  return s.replace(s.find(at), at.size(), at + " texCoord TextureCoordinate { point [ " + uv + "] } texCoordIndex [ " + ti + "]");
}

TEST(VrmlBake, SplitKeepsTexCoordIndexPerCorner) {
  auto b = bakeLift(texturedStrip("0"), texturedStrip("1"), {0, 1, 0.5f}, VrmlBakeOptions::MeshParts::kSplit);
  ASSERT_TRUE(b->scene);
  const Scene* scene = b->scene.get();
  const VrmlBakeReport& report = b->report;
  ASSERT_EQ(report.parts.size(), 3u) << writeVrml(*scene);
  EXPECT_FALSE(report.parts[0].whole);
  std::vector<int> seen(3, 0);
  for (const Statement& st : scene->root.statements) {
    if (st.kind != Statement::Kind::kNode || st.node->type->name != "Shape") continue;
    const Node* ifs = st.node->child("geometry");
    const auto& pts = ifs->child("coord")->value("point").floats();
    const auto& uvs = ifs->child("texCoord")->value("point").floats();
    const auto faces = splitFaces(ifs->value("coordIndex").ints());
    const auto tfaces = splitFaces(ifs->value("texCoordIndex").ints());
    ASSERT_EQ(faces.size(), tfaces.size());
    for (std::size_t f = 0; f < faces.size(); ++f) {
      ASSERT_EQ(faces[f].size(), 4u);
      ASSERT_EQ(tfaces[f].size(), 4u);
      // The quad: the smallest x of its points; its corners in the canonical order q, q+1, q+5, q+4.
      const auto x = [&](std::size_t c) { return pts[3 * static_cast<std::size_t>(faces[f][c])]; };
      const auto y = [&](std::size_t c) { return pts[3 * static_cast<std::size_t>(faces[f][c]) + 1]; };
      const int q = static_cast<int>(std::min({x(0), x(1), x(2), x(3)}));
      ASSERT_TRUE(q >= 0 && q < 3);
      ++seen[static_cast<std::size_t>(q)];
      for (std::size_t c = 0; c < 4; ++c) {
        const int corner = y(c) == 0 ? (x(c) == static_cast<float>(q) ? 0 : 1) : (x(c) == static_cast<float>(q) ? 3 : 2);
        EXPECT_EQ(static_cast<std::size_t>(corner), c) << "the face keeps its corner order";
        const auto t = static_cast<std::size_t>(tfaces[f][c]);
        ASSERT_LT(2 * t + 1, uvs.size());
        EXPECT_NEAR(uvs[2 * t], q + 0.1 * corner, 1e-6) << "quad " << q << " corner " << corner;
        EXPECT_NEAR(uvs[2 * t + 1], 0.5, 1e-6);
      }
    }
  }
  EXPECT_EQ(seen, (std::vector<int>{1, 1, 1}));  // every quad in exactly one part
}

// A strip of `quads` unit quads along x (points i and i + quads + 1 at x = i, y = 0 and 1); the
// expression lifts the first `lifted` points of the y = 0 row, point i by (i + 1) / lifted in z.
std::string longStrip(int quads, int lifted, bool lift) {
  std::string pts, idx;
  for (int row = 0; row < 2; ++row)
    for (int i = 0; i <= quads; ++i) {
      const double z = lift && row == 0 && i < lifted ? static_cast<double>(i + 1) / lifted : 0;
      pts += std::to_string(i) + " " + std::to_string(row) + " " + std::to_string(z) + ", ";
    }
  for (int i = 0; i < quads; ++i) {
    const int a = i, b = i + 1, c = i + 1 + quads + 1, d = i + quads + 1;
    idx += std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + " " + std::to_string(d) + " -1 ";
  }
  return "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord DEF Mesh Coordinate { point [ " + pts +
         "] } coordIndex [ " + idx + "] creaseAngle 3 } }\n";
}

// The bake of that strip over 21 frames, the lift's weight 0, 1, 0, 1, ... (a corner at every
// frame, so every frame is a key), each way of handling its parts: {report, written text}.
std::pair<VrmlBakeReport, std::string> bakeStrip(int quads, int lifted, VrmlBakeOptions::MeshParts parts) {
  std::vector<float> weights;
  for (int f = 0; f < 21; ++f) weights.push_back(static_cast<float>(f % 2));
  auto b = bakeLift(longStrip(quads, lifted, false), longStrip(quads, lifted, true), weights, parts);
  if (!b->scene) return {};
  WriteOptions wo;
  wo.pack_numbers = true;
  return {b->report, writeVrml(*b->scene, wo)};
}

// The default keeps a mesh whole when that writes less than its parts, and splits it when the
// parts write less: checked against the sizes of the forms actually written. A strip whose every
// quad moves or borders a moving one is smaller whole (no Normal nodes, no seam points written
// twice); a long strip with one moving corner is smaller split, and smallest in the shared form
// (the still quads written once, the moving ones without normals).
TEST(VrmlBake, MeshesAreSplitOnlyWhereThePartsAreSmaller) {
  using MP = VrmlBakeOptions::MeshParts;
  {
    auto [chosen, text] = bakeStrip(3, 4, MP::kSmaller);
    auto [split_report, split_text] = bakeStrip(3, 4, MP::kSplit);
    auto [shared_report, shared_text] = bakeStrip(3, 4, MP::kShared);
    auto [whole_report, whole_text] = bakeStrip(3, 4, MP::kWhole);
    EXPECT_LE(text.size(), shared_text.size());
    ASSERT_EQ(chosen.parts.size(), 1u);
    EXPECT_TRUE(chosen.parts[0].whole);
    EXPECT_EQ(chosen.parts[0].points, 8u);
    EXPECT_EQ(chosen.parts[0].keys, 21u);
    EXPECT_EQ(text, whole_text);
    EXPECT_LT(text.size(), split_text.size());
    // Whole, the browser makes the normals: no Normal node is written.
    EXPECT_EQ(text.find("Normal"), std::string::npos) << text;
    EXPECT_NE(split_text.find("NormalInterpolator"), std::string::npos);
  }
  {
    auto [chosen, text] = bakeStrip(60, 1, MP::kSmaller);
    auto [split_report, split_text] = bakeStrip(60, 1, MP::kSplit);
    auto [shared_report, shared_text] = bakeStrip(60, 1, MP::kShared);
    auto [whole_report, whole_text] = bakeStrip(60, 1, MP::kWhole);
    EXPECT_GT(chosen.parts.size(), 1u);
    EXPECT_EQ(text, shared_text);
    EXPECT_LT(text.size(), split_text.size());
    EXPECT_LT(text.size(), whole_text.size());
    // The shared form: the still part and one moving part without a Normal node, so one Normal
    // node in all (the split has one per part).
    ASSERT_EQ(shared_report.parts.size(), 2u);
    EXPECT_NE(shared_report.parts[0].browser_normals, shared_report.parts[1].browser_normals);
    EXPECT_EQ(text.find("NormalInterpolator"), std::string::npos);
    EXPECT_EQ(text.find("Normal {"), text.rfind("Normal {"));
    ASSERT_EQ(whole_report.parts.size(), 1u);
    EXPECT_EQ(whole_report.parts[0].points, 122u);
  }
}

// The bake stage itself, on the same face with the Transform's centre at (1, 0, 0): what both
// writers are given.
TEST(BakedAnimation, TracksByHand) {
  std::vector<test::Parsed> keep;
  DiagnosticSink sink;
  auto rig = rigOf(keep, sink, "1 0 0");
  ASSERT_TRUE(rig);
  anim::WeightTimeline tl = timeline();
  BakeContent content;
  content.points = true;
  auto b = BakedAnimation::make(*rig, tl, BakeTolerance{}, content, sink);
  ASSERT_TRUE(b) << sink.formatAll();
  EXPECT_EQ(b->times, (std::vector<float>{0, 0.1f, 0.2f}));
  EXPECT_NEAR(b->duration, 0.2, 1e-12);
  // The face's size: the diagonal of the triangle's box (1 x 1 x 0).
  EXPECT_NEAR(b->face_size, std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(b->positionTolerance(), 1e-4 * std::sqrt(2.0), 1e-9);
  // Each weight curve on its own: 0, 1, 0.5 and 0, 0, 1 bend at the middle frame, so all keys stay.
  ASSERT_EQ(b->expression_weights.size(), 2u);
  EXPECT_EQ(b->expression_weights[0].track.keys, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(b->expression_weights[1].track.values, (std::vector<float>{0, 0, 1}));
  // One moving mesh (the Normal node is not a point mesh): its third corner, lifted by the weight.
  ASSERT_EQ(b->morphs.size(), 1u);
  EXPECT_EQ(b->morphs[0].expressions, (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(b->morphs[0].moved, (std::vector<std::uint32_t>{2}));
  EXPECT_EQ(b->morphs[0].points.values, (std::vector<float>{0, 1, 0, 0, 1, 1, 0, 1, 0.5f}));
  // The turn: identity, identity, then 90 degrees about Z: (0, 0, sin 45, cos 45).
  ASSERT_EQ(b->rigid.size(), 1u);
  const BakedRigid& r = b->rigid[0];
  ASSERT_EQ(r.rotation.values.size(), 12u);
  EXPECT_NEAR(r.rotation.values[7], 1, 1e-6);
  EXPECT_NEAR(r.rotation.values[10], std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(r.rotation.values[11], std::sqrt(0.5), 1e-6);
  EXPECT_EQ(r.rotation.keys, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(r.translation.keys, r.rotation.keys);
  EXPECT_FALSE(r.translation.varies());
  // Turning 90 degrees about Z around the centre (1, 0, 0) moves the origin to (1, -1, 0):
  // T + C - R C = 0 + (1, 0, 0) - (0, 1, 0).
  ASSERT_EQ(r.pivot_translation.values.size(), 9u);
  EXPECT_NEAR(r.pivot_translation.values[6], 1, 1e-6);
  EXPECT_NEAR(r.pivot_translation.values[7], -1, 1e-6);
  EXPECT_NEAR(r.pivot_translation.values[8], 0, 1e-6);
  EXPECT_NEAR(r.pivot_translation.values[3], 0, 1e-6);
  // A timeline of other expressions is refused.
  tl.names = {"lift"};
  EXPECT_FALSE(BakedAnimation::make(*rig, tl, BakeTolerance{}, content, sink));
}

}  // namespace
}  // namespace iface
