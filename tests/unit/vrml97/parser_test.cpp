// The Annex A grammar, construct by construct; values checked against what the text says.
#include <gtest/gtest.h>

#include "iface/scene/node.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

using test::kHeader;
using test::parse;

Node* root(const test::Parsed& p, std::size_t i = 0) { return p.scene->root.rootNodes().at(i); }

TEST(Parser, HeaderWithTrailingTextAndExtraSpaces) {
  auto p = parse("#VRML V2.0 utf8 Made by hand\nGroup {}\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_EQ(p.scene->header_rest, "Made by hand");
  auto q = parse("#VRML    V2.0   utf8\n");
  EXPECT_FALSE(q.sink.hasErrors()) << q.all();
  EXPECT_EQ(q.sink.warningCount(), 0u);
}

TEST(Parser, CommentsAndCommasAreWhiteSpace) {
  auto p = parse(std::string(kHeader) +
                 "# a comment\nTransform { translation 1,2,3 # trailing\n"
                 "  children [ Group {}, Group {}, ] }\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  Node* t = root(p);
  EXPECT_EQ(t->value("translation").floats(), (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(t->value("children").nodes().size(), 2u);
  EXPECT_EQ(t->comment, "# a comment");
}

TEST(Parser, NumbersOfEveryForm) {
  auto p = parse(std::string(kHeader) +
                 "Transform { translation +1 .5 -2. scale 1e2 2E-1 +3.5e+1 }\n"
                 "Switch { whichChoice 0x1F }\n"
                 "TimeSensor { cycleInterval 1.0000000000001 startTime -1e3 }\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_EQ(root(p, 0)->value("translation").floats(), (std::vector<float>{1.0f, 0.5f, -2.0f}));
  EXPECT_EQ(root(p, 0)->value("scale").floats(), (std::vector<float>{100.0f, 0.2f, 35.0f}));
  EXPECT_EQ(root(p, 1)->value("whichChoice").asInt(), 31);
  EXPECT_EQ(root(p, 2)->value("cycleInterval").asTime(), 1.0000000000001);  // SFTime is a double
  EXPECT_EQ(root(p, 2)->value("startTime").asTime(), -1000.0);
}

TEST(Parser, StringsAndEscapes) {
  auto p = parse(std::string(kHeader) +
                 "WorldInfo { title \"say \\\"hi\\\" \\\\ back\" info [ \"multi\nline\" \"#not a comment\" ] }\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_EQ(root(p)->value("title").asString(), "say \"hi\" \\ back");
  EXPECT_EQ(root(p)->value("info").strings(), (std::vector<std::string>{"multi\nline", "#not a comment"}));
}

TEST(Parser, UnknownEscapeKeepsBackslash) {
  auto p = parse(std::string(kHeader) + "WorldInfo { title \"a\\nb\" }\n");
  ASSERT_FALSE(p.sink.hasErrors());
  EXPECT_EQ(root(p)->value("title").asString(), "a\\nb");
}

TEST(Parser, SFImageWithHexPixels) {
  auto p = parse(std::string(kHeader) +
                 "Shape { appearance Appearance { texture PixelTexture { image 2 1 4 0xFF0000FF 0x00FF00FF } } }\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  Node* tex = root(p)->child("appearance")->child("texture");
  const auto& px = tex->value("image").ints();
  ASSERT_EQ(px.size(), 5u);
  EXPECT_EQ(px[0], 2);
  EXPECT_EQ(px[2], 4);
  EXPECT_EQ(static_cast<std::uint32_t>(px[3]), 0xFF0000FFu);
  EXPECT_EQ(static_cast<std::uint32_t>(px[4]), 0x00FF00FFu);
}

TEST(Parser, SingleMFValuesWithoutBrackets) {
  auto p = parse(std::string(kHeader) +
                 "Shape { geometry IndexedFaceSet { coord Coordinate { point 1 2 3 } coordIndex 0 } }\n"
                 "WorldInfo { info \"one\" }\n"
                 "Group { children Shape {} }\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  Node* ifs = root(p)->child("geometry");
  EXPECT_EQ(ifs->child("coord")->value("point").floats(), (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(ifs->value("coordIndex").ints(), (std::vector<int>{0}));
  EXPECT_EQ(root(p, 1)->value("info").strings().size(), 1u);
  EXPECT_EQ(root(p, 2)->value("children").nodes().size(), 1u);
}

TEST(Parser, EmptyAndTrailingCommaArrays) {
  auto p = parse(std::string(kHeader) + "Coordinate { point [] }\nCoordinate { point [ 1 2 3, 4 5 6, ] }\n",
                 ParseOptions{});
  // Coordinate is not a child node: error at top level (checked elsewhere); values still read.
  Node* a = root(p, 0);
  Node* b = root(p, 1);
  EXPECT_EQ(a->value("point").elementCount(), 0u);
  EXPECT_EQ(b->value("point").elementCount(), 2u);
}

TEST(Parser, SFNodeNull) {
  auto p = parse(std::string(kHeader) + "Shape { appearance NULL geometry Box {} }\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_EQ(root(p)->child("appearance"), nullptr);
  ASSERT_NE(root(p)->get("appearance"), nullptr);  // written explicitly
  EXPECT_EQ(root(p)->child("geometry")->type->name, "Box");
}

TEST(Parser, DefUseSharesTheNode) {
  auto p = parse(std::string(kHeader) +
                 "Group { children [ DEF S Shape { geometry DEF B Box {} } Shape { geometry USE B } ] }\n"
                 "USE S\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  const auto& kids = root(p)->value("children").nodes();
  ASSERT_EQ(kids.size(), 2u);
  EXPECT_EQ(kids[0]->child("geometry"), kids[1]->child("geometry"));
  EXPECT_EQ(kids[0]->def_name, "S");
  EXPECT_EQ(root(p, 1), kids[0]);  // USE as a root statement
}

TEST(Parser, UseTakesTheNearestDef) {
  auto p = parse(std::string(kHeader) + "DEF A Group {}\nDEF A Transform {}\nUSE A\n");
  EXPECT_FALSE(p.sink.hasErrors());
  EXPECT_EQ(p.sink.warningCount(), 1u);
  EXPECT_EQ(root(p, 2), root(p, 1));
  EXPECT_EQ(root(p, 2)->type->name, "Transform");
}

TEST(Parser, ProtoWithIsAndEvents) {
  auto p = parse(std::string(kHeader) +
                 "PROTO Lamp [ exposedField SFColor c 1 0 0 field SFFloat r 2 eventIn SFBool on eventOut SFTime t ] {\n"
                 "  Shape { appearance Appearance { material Material { diffuseColor IS c } } geometry Sphere { radius IS r } }\n"
                 "}\n"
                 "DEF L Lamp { c 0 1 0 }\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  const auto& st = p.scene->root.statements;
  ASSERT_EQ(st.size(), 2u);
  ASSERT_EQ(st[0].kind, Statement::Kind::kProto);
  const ProtoDecl* proto = st[0].proto;
  EXPECT_EQ(proto->type.fields.size(), 4u);
  EXPECT_EQ(proto->type.fields[0].default_value.floats(), (std::vector<float>{1, 0, 0}));
  Node* lamp = root(p);
  EXPECT_TRUE(lamp->isProtoInstance());
  EXPECT_EQ(lamp->value("c").floats(), (std::vector<float>{0, 1, 0}));
  EXPECT_EQ(lamp->value("r").asFloat(), 2.0f);  // the PROTO default
  const Node* body = proto->firstBodyNode();
  ASSERT_NE(body, nullptr);
  Node* mat = body->child("appearance")->child("material");
  ASSERT_EQ(mat->entries.size(), 1u);
  EXPECT_EQ(mat->entries[0].is_ref, "c");
}

TEST(Parser, ProtoInstanceTakesTheClassOfItsFirstNode) {
  auto p = parse(std::string(kHeader) + "PROTO Red [] { Material { diffuseColor 1 0 0 } }\n"
                                        "Shape { appearance Appearance { material Red {} } }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  auto q = parse(std::string(kHeader) + "PROTO Red [] { Material { diffuseColor 1 0 0 } }\n"
                                        "Shape { geometry Red {} }\n");
  ASSERT_EQ(q.errors().size(), 1u) << q.all();
  EXPECT_EQ(q.errors()[0], "3:18: error: PROTO Red node is not allowed in field 'geometry' of Shape: expected a geometry node");
}

TEST(Parser, NestedProtosAndProtoInNodeBody) {
  auto p = parse(std::string(kHeader) +
                 "PROTO Outer [] { PROTO Inner [] { Group {} } Inner {} }\n"
                 "Group { PROTO Local [] { Group {} } children [ Local {} ] ROUTE T.fraction_changed TO I.set_fraction }\n"
                 "DEF T TimeSensor {} DEF I ScalarInterpolator {}\n");
  // The ROUTE inside the Group names nodes DEF'd after it: an error (clause 4.10.2).
  ASSERT_EQ(p.errors().size(), 2u) << p.all();
  Node* g = root(p);
  ASSERT_EQ(g->inner.size(), 2u);
  EXPECT_EQ(g->inner[0].first, 0u);
  EXPECT_EQ(g->inner[0].second.kind, Statement::Kind::kProto);
  EXPECT_EQ(g->inner[1].first, 1u);  // after the children entry
}

TEST(Parser, ExternProtoUnresolvedIsAWarningAndStillChecked) {
  auto p = parse(std::string(kHeader) +
                 "EXTERNPROTO Far [ exposedField SFBool on field MFString names ] [ \"urn:x:far\", \"http://x/far.wrl\" ]\n"
                 "Far { on TRUE names \"a\" }\nFar { off TRUE }\n");
  ASSERT_EQ(p.errors().size(), 1u) << p.all();
  EXPECT_EQ(p.errors()[0], "4:7: error: unknown field 'off' in EXTERNPROTO Far");
  EXPECT_EQ(p.sink.warningCount(), 1u);
  const ProtoDecl* ep = p.scene->root.statements[0].proto;
  EXPECT_TRUE(ep->is_extern);
  EXPECT_EQ(ep->urls, (std::vector<std::string>{"urn:x:far", "http://x/far.wrl"}));
}

TEST(Parser, ExternProtoToBuiltinUrn) {
  auto p = parse(std::string(kHeader) +
                 "EXTERNPROTO MyShape [ exposedField SFNode geometry ] \"urn:web3d:vrml97:node:Shape\"\n"
                 "Transform { children MyShape { geometry Box {} } }\n");
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_EQ(p.sink.warningCount(), 0u) << p.all();
}

TEST(Parser, RoutesWithExposedFieldAliases) {
  auto p = parse(std::string(kHeader) +
                 "DEF T TimeSensor {} DEF P PositionInterpolator {} DEF X Transform {}\n"
                 "ROUTE T.fraction_changed TO P.set_fraction\n"
                 "ROUTE P.value_changed TO X.set_translation\n"
                 "ROUTE X.translation_changed TO X.translation\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  const auto& st = p.scene->root.statements;
  ASSERT_EQ(st.size(), 6u);
  const Route* r = st[3].route;
  EXPECT_EQ(r->from_node, "T");
  EXPECT_EQ(r->to_event, "set_fraction");
  EXPECT_EQ(r->from, root(p, 0));
}

TEST(Parser, ScriptInterfaceAndSource) {
  auto p = parse(std::string(kHeader) +
                 "DEF S Script {\n  eventIn SFFloat tick\n  field SFInt32 n 3\n  eventOut SFString msg\n"
                 "  field SFNode self USE S\n"
                 "  url \"javascript: function tick(v) { msg = 'x'; }\"\n  directOutput TRUE\n}\n"
                 "DEF T TimeSensor {}\nROUTE T.fraction_changed TO S.tick\n");
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  Node* s = root(p);
  ASSERT_EQ(s->script_fields.size(), 4u);
  EXPECT_EQ(s->script_fields[1].name, "n");
  EXPECT_EQ(s->value("n").asInt(), 3);
  EXPECT_EQ(s->value("self").asNode(), s);  // a Script may refer to itself
  EXPECT_EQ(s->value("url").asString(), "javascript: function tick(v) { msg = 'x'; }");
  EXPECT_TRUE(s->value("directOutput").asBool());
  EXPECT_TRUE(s->entries[0].declaration);
}

TEST(Parser, FileWithoutHeaderIsReadWithAWarning) {
  auto p = parse("Group { children Shape { geometry Box {} } }\n");
  EXPECT_FALSE(p.sink.hasErrors());
  ASSERT_EQ(p.lines().size(), 1u);
  EXPECT_EQ(p.lines()[0], "1:1: warning: missing header '#VRML V2.0 utf8'; reading the file as VRML97");
  EXPECT_EQ(p.scene->root.rootNodes().size(), 1u);
}

TEST(Parser, ByteOrderMark) {
  auto p = parse("\xEF\xBB\xBF#VRML V2.0 utf8\nGroup { foo 1 }\n");
  ASSERT_EQ(p.errors().size(), 1u);
  EXPECT_EQ(p.errors()[0], "2:9: error: unknown field 'foo' in Group");
}

TEST(Parser, Utf8NamesAndColumns) {
  auto p = parse(std::string(kHeader) + "DEF Tête Group { xé 1 }\n");
  ASSERT_EQ(p.errors().size(), 1u);
  EXPECT_EQ(p.errors()[0], "2:18: error: unknown field 'xé' in Group");
  EXPECT_EQ(root(p)->def_name, "Tête");
}

TEST(Parser, LargeArraysReadExactly) {
  std::string text = std::string(kHeader) + "Shape { geometry IndexedFaceSet { coord Coordinate { point [";
  for (int i = 0; i < 30000; ++i) text += std::to_string(i) + ".25 " + std::to_string(-i) + " 1e-3, ";
  text += "] } coordIndex [";
  for (int i = 0; i < 30000; ++i) text += std::to_string(i) + " ";
  text += "] } }\n";
  auto p = parse(text);
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  Node* ifs = root(p)->child("geometry");
  const auto& pts = ifs->child("coord")->value("point").floats();
  ASSERT_EQ(pts.size(), 90000u);
  EXPECT_EQ(pts[3 * 12345], 12345.25f);
  EXPECT_EQ(pts[3 * 12345 + 1], -12345.0f);
  EXPECT_EQ(pts[3 * 12345 + 2], 0.001f);
  EXPECT_EQ(ifs->value("coordIndex").ints().size(), 30000u);
  EXPECT_EQ(ifs->value("coordIndex").ints().capacity(), 30000u);  // counted, allocated once
}

}  // namespace
}  // namespace iface
