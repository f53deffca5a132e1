// Lenient reading (ParseOptions::lenient): what other browsers' extensions add is skipped with a
// warning at its position, the rest of the file is read as in strict mode. Expected positions are
// counted by hand in each snippet.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>

#include "exporters/vrml/writer.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

test::Parsed lenient(const std::string& body) {
  ParseOptions o;
  o.lenient = true;
  return test::parse(std::string(test::kHeader) + body, o);
}

// What a lenient read kept, written and read again strictly: no error, `nodes` nodes.
void expectWritesBack(const test::Parsed& p, std::size_t nodes) {
  const std::string text = writeVrml(*p.scene);
  auto again = test::parse(text);
  EXPECT_FALSE(again.sink.hasErrors()) << again.all() << text;
  EXPECT_EQ(again.scene->nodeCount(), nodes);
}

TEST(Lenient, UnknownNodeSkippedWholeSiblingsSurvive) {
  auto p = lenient("Group { children [\n"
                   "  KbdSensor { enabled TRUE keys [ \"a\" \"b\" ] inner Transform { } }\n"
                   "  Shape { geometry Box { } }\n"
                   "] }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_THAT(p.lines(), ElementsAre("3:3: warning: unknown node type 'KbdSensor' (a Cortona extension): skipped with its body"));
  const Node* g = p.scene->root.rootNodes()[0];
  ASSERT_EQ(g->value("children").nodes().size(), 1u);
  EXPECT_EQ(g->value("children").nodes()[0]->type->name, "Shape");
  ASSERT_EQ(p.scene->dropped.size(), 1u);
  EXPECT_EQ(p.scene->dropped[0].kind, DroppedItem::Kind::kNode);
  EXPECT_EQ(p.scene->dropped[0].extension, "a Cortona extension");
}

TEST(Lenient, NestedUnknownNodesEachWarnedAtTheirPosition) {
  auto p = lenient("Foo { child Bar { x 1 } other [ Baz { } ] }\nTransform { }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  std::vector<std::string> at;
  for (const Diagnostic& d : p.sink.diagnostics()) at.push_back(std::to_string(d.loc.line) + ":" + std::to_string(d.loc.col));
  EXPECT_THAT(at, ElementsAre("2:1", "2:13", "2:33"));
  EXPECT_EQ(p.scene->root.rootNodes().size(), 1u);
}

TEST(Lenient, UnknownFieldSkippedWithItsValue) {
  auto p = lenient("Transform { normalTexture ImageTexture { url \"n.png\" } bogus [ 1 2 3 ] translation 1 2 3 }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  ASSERT_EQ(p.sink.warningCount(), 2u) << p.all();
  EXPECT_THAT(p.lines()[0], HasSubstr("unknown field 'normalTexture' in Transform (a Castle Game Engine extension): skipped"));
  EXPECT_THAT(p.scene->root.rootNodes()[0]->value("translation").floats(), ElementsAre(1, 2, 3));
}

TEST(Lenient, WrongTypedValueSkippedWithItsField) {
  auto p = lenient("Transform { translation 1 2 scale 2 3 4 }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  ASSERT_EQ(p.sink.warningCount(), 1u);
  EXPECT_THAT(p.lines()[0], HasSubstr("the field is skipped"));
  const Node* t = p.scene->root.rootNodes()[0];
  EXPECT_EQ(t->get("translation"), nullptr);
  EXPECT_THAT(t->value("scale").floats(), ElementsAre(2, 3, 4));
  ASSERT_EQ(p.scene->dropped.size(), 1u);
  EXPECT_EQ(p.scene->dropped[0].kind, DroppedItem::Kind::kValue);
}

TEST(Lenient, RoutesNamingSkippedNodesAreDropped) {
  auto p = lenient("DEF K KbdSensor { }\n"
                   "DEF T Transform { }\n"
                   "ROUTE K.keyPress TO T.set_translation\n"
                   "DEF P PlaneSensor { }\n"
                   "ROUTE P.isOver TO T.set_translation\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_EQ(p.sink.warningCount(), 3u) << p.all();
  std::size_t routes = 0;
  for (const Statement& st : p.scene->root.statements) routes += st.kind == Statement::Kind::kRoute;
  EXPECT_EQ(routes, 0u);
  EXPECT_EQ(p.scene->dropped.size(), 3u);
}

// One hand-written file with a node of each recognised set, and one of none: every warning names
// its set (or none) at the type name's position, counted by hand (line 1 is the header).
TEST(Lenient, KnownExtensionSetsNamedAtTheirPositions) {
  auto p = lenient("Group { children [\n"                                      // line 2
                   "  DEF MIDI MidiControl { deviceName \"keys\" channel 1 }\n"  // 3: col 12
                   "  AudioControl { direction 0 0 1 }\n"                    // 4: col 3
                   "    MidiTime { }\n"                                      // 5: col 5
                   "  KbdSensor { }\n"                                       // 6: col 3
                   "  Shape { geometry NurbsSurface { } }\n"                 // 7: col 20
                   "  Teapot { } MenuSensor { }\n"                           // 8: cols 3, 14
                   "  TriangleSet { }\n"                                     // 9: col 3
                   "  PerfectlyUnknown { }\n"                                // 10: col 3
                   "] }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_THAT(p.lines(),
              ElementsAre("3:12: warning: unknown node type 'MidiControl' (a FreeWRL extension): skipped with its body",
                          "4:3: warning: unknown node type 'AudioControl' (a FreeWRL extension): skipped with its body",
                          "5:5: warning: unknown node type 'MidiTime' (a FreeWRL extension): skipped with its body",
                          "6:3: warning: unknown node type 'KbdSensor' (a Cortona extension): skipped with its body",
                          "7:20: warning: unknown node type 'NurbsSurface' (a node of the VRML97 NURBS extension "
                          "proposal): skipped with its body",
                          "8:3: warning: unknown node type 'Teapot' (a Castle Game Engine extension): skipped with its body",
                          "8:14: warning: unknown node type 'MenuSensor' (a blaxxun/Bitmanagement Contact extension): "
                          "skipped with its body",
                          "9:3: warning: unknown node type 'TriangleSet' (an X3D node): skipped with its body",
                          ::testing::StartsWith("10:3: warning: unknown node type 'PerfectlyUnknown'")));
  EXPECT_THAT(p.lines().back(), ::testing::Not(HasSubstr("extension")));
  ASSERT_EQ(p.scene->dropped.size(), 9u);
  EXPECT_EQ(p.scene->dropped[0].extension, "a FreeWRL extension");
  EXPECT_EQ(p.scene->dropped[0].loc.line, 3);
  EXPECT_EQ(p.scene->dropped[0].loc.col, 12);
  EXPECT_EQ(p.scene->dropped[8].extension, "");
  // The Shape keeps its place with no geometry; the Group has nothing else.
  const Node* g = p.scene->root.rootNodes()[0];
  ASSERT_EQ(g->value("children").nodes().size(), 1u);
  EXPECT_EQ(g->value("children").nodes()[0]->type->name, "Shape");
}

// Strict reading (check) names the set as well: it is the hint a user needs to decide.
TEST(Lenient, StrictErrorNamesFreeWrlSet) {
  auto p = test::parse(std::string(test::kHeader) + "Group { children [ MidiTime { } ] }\n");
  EXPECT_THAT(p.errors(), ElementsAre("2:20: error: unknown node type 'MidiTime' (a FreeWRL extension)"));
}

TEST(Lenient, StrictReadStillRefuses) {
  auto p = test::parse(std::string(test::kHeader) + "Group { children [ KbdSensor { } ] }\n");
  EXPECT_THAT(p.errors(), ElementsAre("2:20: error: unknown node type 'KbdSensor' (a Cortona extension)"));
  EXPECT_TRUE(p.scene->dropped.empty());
}

TEST(Lenient, FormattedOutputIsStrictVrml97) {
  auto p = lenient("Group { children [ Teapot { } Shape { geometry Sphere { solid FALSE } } ] }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  expectWritesBack(p, 3);  // Group, Shape, Sphere
}

TEST(Lenient, WhatASkippedFieldHeldGoesWithIt) {
  // The children list of the Group holds two DEFs and a ROUTE between them (read as if after the
  // ']'), then ends with '}' instead of ']', which skips the whole field: the ROUTE inside must go
  // with the nodes it names, and so must a later ROUTE to them (found by fuzz_vrml: the written
  // text named nodes it no longer had). Line 1 is the header.
  auto p = lenient("Group { children [\n"
                   "  DEF B TimeSensor { }\n"
                   "  DEF S ScalarInterpolator { }\n"
                   "  ROUTE B.fraction_changed TO S.set_fraction\n"
                   "}\n"
                   "ROUTE B.fraction_changed TO S.set_fraction\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  std::string all = p.all();
  EXPECT_THAT(all, HasSubstr("6:1: warning: expected a node or ']' in field 'children', found '}': the field is skipped"));
  EXPECT_THAT(all, HasSubstr("5:3: warning: ROUTE B.fraction_changed TO S.set_fraction was written inside the skipped "
                             "field 'children'; the ROUTE is dropped"));
  EXPECT_THAT(all, HasSubstr("7:7: warning: ROUTE B.fraction_changed TO S.set_fraction names 'B', which is inside "
                             "something skipped; the ROUTE is dropped"));
  expectWritesBack(p, 1);  // the Group
}

// A PROTO declared inside a skipped field, or in the body of a node of unknown type, goes with
// what is skipped, and so does its name: a later instance is an unknown node, skipped with a
// warning (found twice by fuzz_vrml: the written text used a PROTO it no longer declared).
// Line 1 is the header.
TEST(Lenient, AProtoInSomethingSkippedTakesItsNameAlong) {
  struct Case {
    const char* body;
    const char* dropped;  // the PROTO's warning
    const char* unknown;  // the later instance's
    std::size_t nodes;    // what is written back
  };
  for (const Case& c : {Case{"Group { children [\n"
                             "  PROTO P [ ] { Group { } }\n"
                             "}\n"
                             "P { }\n",
                             "3:3: warning: PROTO P was written inside the skipped field 'children'; it is dropped",
                             "5:1: warning: unknown node type 'P': skipped with its body", 1},  // the Group
                        Case{"Transfkrm {\n"
                             "  PROTO Red [ ] { Material { diffuseColor 1 0 0 } }\n"
                             "}\n"
                             "Shape { appearance Appearance { material Red { } } }\n",
                             "3:3: warning: PROTO Red was written inside the skipped node 'Transfkrm'; it is dropped",
                             "5:42: warning: unknown node type 'Red': skipped with its body", 2}}) {  // Shape, Appearance
    auto p = lenient(c.body);
    EXPECT_FALSE(p.sink.hasErrors()) << p.all();
    EXPECT_THAT(p.all(), HasSubstr(c.dropped));
    EXPECT_THAT(p.all(), HasSubstr(c.unknown));
    expectWritesBack(p, c.nodes);
  }
}

// A PROTO declared inside a field's [ ] and used further down the same list: the lenient read
// keeps the declaration before the field, where the nodes after it in the list still see it
// (found by fuzz_vrml: kept after the ']', the written text used the PROTO before declaring it).
// The strict read says where it goes. Line 1 is the header.
TEST(Lenient, AProtoInAListIsKeptBeforeTheField) {
  const std::string body = "Group { children [\n"
                           "  PROTO P [ ] { Group { } }\n"
                           "  P { }\n"
                           "] }\n";
  auto strict = test::parse(std::string(test::kHeader) + body);
  EXPECT_THAT(strict.all(), HasSubstr("3:3: error: PROTO statement inside the [ ] of field 'children' of Group: move it "
                                      "before `children`"));
  auto p = lenient(body);
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_THAT(p.all(), HasSubstr("3:3: warning: PROTO statement inside the [ ] of field 'children' of Group: read as if "
                                 "written before the field"));
  const std::string text = writeVrml(*p.scene);
  EXPECT_LT(text.find("PROTO P"), text.find("children")) << text;
  expectWritesBack(p, 3);  // the Group, the instance of P and the Group of its body
  // A ROUTE stays after the ']' (the nodes it joins are in the list).
  auto r = lenient("DEF G Group { children [\n"
                   "  DEF T TimeSensor { }\n"
                   "  ROUTE T.isActive TO T.set_enabled\n"
                   "] }\n");
  EXPECT_FALSE(r.sink.hasErrors()) << r.all();
  const std::string rt = writeVrml(*r.scene);
  EXPECT_GT(rt.find("ROUTE T.isActive"), rt.find("TimeSensor")) << rt;
  expectWritesBack(r, 2);
}

// The same for a PROTO written in the body of a node inside the skipped field (found by fuzz_vrml:
// the PROTO was already the Sphere's own statement when the field was skipped). Line 1 is the
// header.
TEST(Lenient, AProtoInANodeOfASkippedFieldTakesItsNameAlong) {
  auto p = lenient("Group { children [\n"
                   "  Shape { geometry Sphere { PROTO P [ ] { Group { } } } }\n"
                   "}\n"
                   "P { }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  std::string all = p.all();
  EXPECT_THAT(all, HasSubstr("3:29: warning: PROTO P was written inside the skipped field 'children'; it is dropped"));
  EXPECT_THAT(all, HasSubstr("5:1: warning: unknown node type 'P': skipped with its body"));
  auto again = test::parse(writeVrml(*p.scene));
  EXPECT_FALSE(again.sink.hasErrors()) << again.all() << writeVrml(*p.scene);
  EXPECT_EQ(again.scene->nodeCount(), 1u);  // the Group
}

// A PROTO written in the body of a known node inside a node of unknown type goes with it too.
TEST(Lenient, AProtoInANodeOfAnUnknownNodeTakesItsNameAlong) {
  auto p = lenient("KbdSensor { geometry Sphere { PROTO P [ ] { Group { } } } }\n"
                   "P { }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  std::string all = p.all();
  EXPECT_THAT(all, HasSubstr("was written inside the skipped node 'KbdSensor'; it is dropped"));
  EXPECT_THAT(all, HasSubstr("3:1: warning: unknown node type 'P': skipped with its body"));
  auto again = test::parse(writeVrml(*p.scene));
  EXPECT_FALSE(again.sink.hasErrors()) << again.all() << writeVrml(*p.scene);
}

// Bad input: clear errors, no crash, no hang.
TEST(Lenient, SkippedNodeThatNeverCloses) {
  auto p = lenient("Group { children [\n  KbdSensor { keys [ \"a\" \n");
  ASSERT_TRUE(p.sink.hasErrors());
  EXPECT_THAT(p.all(), HasSubstr("3:13: error: '{' of 'KbdSensor' is not closed"));
}

TEST(Lenient, DeeplyNestedUnknownNodes) {
  std::string body;
  for (int i = 0; i < 100000; ++i) body += "Foo { x ";
  auto t0 = std::chrono::steady_clock::now();
  auto p = lenient(body);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(p.sink.hasErrors());
  EXPECT_THAT(p.all(), HasSubstr("nesting limit"));
  EXPECT_LT(seconds, 10.0);  // a guard against a hang, not a speed target
}

}  // namespace
}  // namespace iface
