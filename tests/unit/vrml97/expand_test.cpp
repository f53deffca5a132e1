// The expanded view of PROTO instances (clause 4.8.3).
#include "iface/scene/expand.h"

#include <gtest/gtest.h>

#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

std::unique_ptr<Scene> expand(const std::string& text, DiagnosticSink* sink_out = nullptr) {
  auto p = test::parse("#VRML V2.0 utf8\n" + text);
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  DiagnosticSink sink;
  auto e = expandPrototypes(*p.scene, sink);
  if (sink_out) *sink_out = sink;
  // The expanded scene refers to nothing in the parsed one: keep the parse alive only here.
  static std::vector<std::unique_ptr<Scene>> keep;
  keep.push_back(std::move(p.scene));
  return e;
}

TEST(Expand, InstanceBecomesItsFirstBodyNodeWithIsValues) {
  auto s = expand(
      "PROTO Ball [ field SFFloat r 0.5 exposedField SFColor c 1 0 0 ] {\n"
      "  Shape { appearance Appearance { material Material { diffuseColor IS c } } geometry Sphere { radius IS r } }\n"
      "}\n"
      "Transform { children [ Ball { r 2 } Ball { } ] }\n");
  Node* t = s->root.rootNodes().at(0);
  const auto& kids = t->value("children").nodes();
  ASSERT_EQ(kids.size(), 2u);
  for (Node* k : kids) EXPECT_EQ(k->type->name, "Shape");
  EXPECT_EQ(kids[0]->child("geometry")->value("radius").asFloat(), 2.0f);
  EXPECT_EQ(kids[1]->child("geometry")->value("radius").asFloat(), 0.5f);  // the default
  EXPECT_EQ(kids[1]->child("appearance")->child("material")->value("diffuseColor").floats(),
            (std::vector<float>{1, 0, 0}));
  EXPECT_NE(kids[0], kids[1]);  // each instance is its own copy
}

TEST(Expand, NestedInstancesAndSharedValues) {
  auto s = expand(
      "PROTO Inner [ field SFNode g NULL ] { Shape { geometry IS g } }\n"
      "PROTO Outer [ field SFNode geo Box {} ] { Group { children [ Inner { g IS geo } Inner { g IS geo } ] } }\n"
      "Outer { geo Cone { height 3 } }\n");
  Node* g = s->root.rootNodes().at(0);
  ASSERT_EQ(g->type->name, "Group");
  const auto& kids = g->value("children").nodes();
  ASSERT_EQ(kids.size(), 2u);
  Node* a = kids[0]->child("geometry");
  Node* b = kids[1]->child("geometry");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->type->name, "Cone");
  EXPECT_EQ(a->value("height").asFloat(), 3.0f);
  EXPECT_EQ(a, b);  // one value passed by IS twice is one node
}

TEST(Expand, RoutesReachTheBoundBodyNodes) {
  auto s = expand(
      "PROTO Mover [ eventIn SFFloat set_fraction exposedField SFVec3f pos 0 0 0 ] {\n"
      "  DEF T Transform { translation IS pos children Shape { geometry Box {} } }\n"
      "  DEF PI PositionInterpolator { key [0 1] keyValue [0 0 0 1 0 0] set_fraction IS set_fraction }\n"
      "  ROUTE PI.value_changed TO T.set_translation\n"
      "}\n"
      "DEF M Mover {}\nDEF C TimeSensor { loop TRUE }\nROUTE C.fraction_changed TO M.set_fraction\n");
  auto roots = s->root.rootNodes();
  // M (the Transform), C, and the Switch holding the PROTO body's other node.
  ASSERT_EQ(roots.size(), 3u);
  EXPECT_EQ(roots[0]->type->name, "Transform");
  EXPECT_EQ(roots[0]->def_name, "M");
  Node* sw = roots[2];
  ASSERT_EQ(sw->type->name, "Switch");
  EXPECT_EQ(sw->value("whichChoice").asInt(), -1);
  Node* pi = sw->value("choice").nodes().at(0);
  EXPECT_EQ(pi->type->name, "PositionInterpolator");
  std::vector<const Route*> routes;
  for (const Statement& st : s->root.statements)
    if (st.kind == Statement::Kind::kRoute) routes.push_back(st.route);
  ASSERT_EQ(routes.size(), 2u);
  const Route* outer = routes[0]->to_event == "set_fraction" ? routes[0] : routes[1];
  const Route* inner = outer == routes[0] ? routes[1] : routes[0];
  // The file's ROUTE to M.set_fraction now reaches the interpolator inside the body.
  EXPECT_EQ(outer->from, roots[1]);
  EXPECT_EQ(outer->to, pi);
  EXPECT_EQ(outer->to_event, "set_fraction");
  // The body's own ROUTE connects the copies.
  EXPECT_EQ(inner->from, pi);
  EXPECT_EQ(inner->to, roots[0]);
  EXPECT_EQ(inner->to_event, "set_translation");
}

TEST(Expand, BuiltinUrnAndUnresolvedExternProto) {
  DiagnosticSink sink;
  auto s = expand(
      "EXTERNPROTO MyShape [ exposedField SFNode geometry ] \"urn:web3d:vrml97:node:Shape\"\n"
      "EXTERNPROTO Far [ exposedField SFFloat x ] \"http://example.com/far.wrl\"\n"
      "MyShape { geometry Box {} }\nFar { x 1 }\n",
      &sink);
  auto roots = s->root.rootNodes();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(roots[0]->type->name, "Shape");
  EXPECT_TRUE(roots[0]->type->builtin);
  EXPECT_EQ(roots[0]->child("geometry")->type->name, "Box");
  EXPECT_EQ(roots[1]->type->name, "Far");  // left as it is, with a warning
  ASSERT_EQ(sink.warningCount(), 1u);
  EXPECT_EQ(formatDiagnostic(sink.diagnostics()[0]),
            "test.wrl:5:1: warning: instance of EXTERNPROTO Far is not expanded (it is not resolved)");
}

TEST(Expand, SharingOutsideProtosIsKept) {
  auto s = expand("DEF S Shape { geometry Box {} }\nTransform { children USE S }\n");
  auto roots = s->root.rootNodes();
  EXPECT_EQ(roots[1]->value("children").nodes().at(0), roots[0]);
}

}  // namespace
}  // namespace iface
