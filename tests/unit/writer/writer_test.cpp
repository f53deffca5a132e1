// The canonical writer: the layout rules (docs/vrml-writer.md), losslessness and idempotence.
#include "exporters/vrml/writer.h"

#include <gtest/gtest.h>

#include "iface/scene/scene_compare.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

std::string fmt(const std::string& text) {
  auto p = test::parse(text);
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  return writeVrml(*p.scene);
}

// The layout, written out by hand from the rules in docs/vrml-writer.md.
TEST(Writer, CanonicalLayout) {
  std::string in =
      "#VRML V2.0 utf8   exported\n"
      "# lead comment\n"
      "DEF T Transform { translation 0 1.50 0 children [ Shape { geometry Box { size 1 2 3 } } ] }\n"
      "DEF C TimeSensor { loop TRUE } ROUTE C.fraction_changed TO I.set_fraction DEF I ScalarInterpolator { key [0 1] keyValue [0 1] }\n"
      "ROUTE C.fraction_changed TO I.set_fraction\nROUTE I.value_changed TO I.set_fraction\n";
  std::string expected =
      "#VRML V2.0 utf8 exported\n"
      "\n"
      "# lead comment\n"
      "DEF T Transform {\n"
      "  translation 0 1.5 0\n"
      "  children [\n"
      "    Shape {\n"
      "      geometry Box {\n"
      "        size 1 2 3\n"
      "      }\n"
      "    }\n"
      "  ]\n"
      "}\n"
      "\n"
      "DEF C TimeSensor {\n"
      "  loop TRUE\n"
      "}\n";
  auto p = test::parse(in);
  // The first ROUTE names I before its DEF: an error; fmt of the rest is checked below.
  ASSERT_EQ(p.errors().size(), 1u) << p.all();
  std::string good = in;
  good.replace(good.find("ROUTE C.fraction_changed TO I.set_fraction DEF"), 43, "");
  std::string out = fmt(good);
  EXPECT_EQ(out.substr(0, expected.size()), expected);
  EXPECT_NE(out.find("DEF I ScalarInterpolator {\n  key [ 0 1 ]\n  keyValue [ 0 1 ]\n}\n\n"
                     "ROUTE C.fraction_changed TO I.set_fraction\nROUTE I.value_changed TO I.set_fraction\n"),
            std::string::npos)
      << out;
}

TEST(Writer, ProtoExternProtoScriptLayout) {
  std::string out = fmt(
      "#VRML V2.0 utf8\nPROTO P [ exposedField SFColor c 1 0 0 eventIn SFBool go ] { Material { diffuseColor IS c } }\n"
      "EXTERNPROTO E [ field SFFloat f ] \"urn:x\"\n"
      "Script { eventIn SFBool go field SFString s \"a\\\"b\" url \"javascript: x();\" }\n");
  EXPECT_EQ(out,
            "#VRML V2.0 utf8\n\n"
            "PROTO P [\n"
            "  exposedField SFColor c 1 0 0\n"
            "  eventIn SFBool go\n"
            "] {\n"
            "  Material {\n"
            "    diffuseColor IS c\n"
            "  }\n"
            "}\n\n"
            "EXTERNPROTO E [\n"
            "  field SFFloat f\n"
            "] [ \"urn:x\" ]\n\n"
            "Script {\n"
            "  eventIn SFBool go\n"
            "  field SFString s \"a\\\"b\"\n"
            "  url [ \"javascript: x();\" ]\n"
            "}\n");
}

TEST(Writer, LongArraysOneElementPerLineAndIndexRows) {
  std::string in = "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [";
  for (int i = 0; i < 12; ++i) in += " " + std::to_string(i) + ".5 0 1,";
  in += "] } coordIndex [ 0 1 2 -1 3 4 5 6 -1 7 8 9 ] } }\n";
  std::string out = fmt(in);
  EXPECT_NE(out.find("      point [\n        0.5 0 1,\n        1.5 0 1,\n"), std::string::npos) << out;
  EXPECT_NE(out.find("        11.5 0 1\n      ]\n"), std::string::npos) << out;
  EXPECT_NE(out.find("    coordIndex [\n      0 1 2 -1\n      3 4 5 6 -1\n      7 8 9\n    ]\n"), std::string::npos) << out;
}

// pack_numbers: a long point list fills lines up to the width (here 30 characters after the
// indent), points separated by spaces; index fields keep their rows; the text reads back equal.
TEST(Writer, PackedNumbersFillLines) {
  std::string in = "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [";
  for (int i = 0; i < 12; ++i) in += " " + std::to_string(i) + ".5 0 1,";
  in += "] } coordIndex [ 0 1 2 -1 3 4 5 6 -1 7 8 9 ] } }\n";
  auto p = test::parse(in);
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  WriteOptions o;
  o.pack_numbers = true;
  o.line_width = 30;
  std::string out = writeVrml(*p.scene, o);
  // ".5 0 1 1.5 0 1 2.5 0 1 3.5 0 1" (no 0 before the point) passes 30 characters with its fourth point.
  EXPECT_NE(out.find("      point [\n        .5 0 1 1.5 0 1 2.5 0 1 3.5 0 1\n        4.5 0 1 5.5 0 1 6.5 0 1 7.5 0 1\n"
                     "        8.5 0 1 9.5 0 1 10.5 0 1 11.5 0 1\n      ]\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("    coordIndex [\n      0 1 2 -1\n      3 4 5 6 -1\n      7 8 9\n    ]\n"), std::string::npos) << out;
  auto again = test::parse(out);
  ASSERT_FALSE(again.sink.hasErrors()) << again.all();
  EXPECT_EQ(writeVrml(*again.scene), writeVrml(*p.scene));
}

TEST(Writer, PixelsInHexOneRowPerLine) {
  std::string out = fmt("#VRML V2.0 utf8\nShape { appearance Appearance { texture PixelTexture { image 2 2 3 "
                        "0xFF0000 0x00FF00 255 16777215 } } }\n");
  EXPECT_NE(out.find("      image 2 2 3\n        0xFF0000 0xFF00\n        0xFF 0xFFFFFF\n    }\n"), std::string::npos) << out;
}

TEST(Writer, NumbersAreShortestAndExact) {
  std::string out = fmt("#VRML V2.0 utf8\nTransform { translation 0.100000001 -0 1e-7 scale 3.14159265358979 1 1 }\n"
                        "TimeSensor { cycleInterval 0.1 startTime 1234567890.123456 }\n");
  EXPECT_NE(out.find("translation 0.1 -0 1e-07"), std::string::npos) << out;
  EXPECT_NE(out.find("scale 3.1415927 1 1"), std::string::npos) << out;
  EXPECT_NE(out.find("startTime 1234567890.123456"), std::string::npos) << out;
}

TEST(Writer, RoundTripIsLosslessAndIdempotent) {
  std::string in =
      "#VRML V2.0 utf8\n"
      "# header comment\n"
      "PROTO Lamp [ exposedField SFColor c 1 0 0 field MFNode extra [ DEF G Group {} USE G ] ] {\n"
      "  PROTO Inner [] { Group {} }\n"
      "  DEF Body Transform { children [ Inner {} ] }\n"
      "  ROUTE Body.translation_changed TO Body.set_translation\n"
      "}\n"
      "DEF A Shape { appearance DEF App Appearance { material Material {} } geometry Sphere {} }\n"
      "Group {\n  # about the children\n  children [ USE A Shape { appearance USE App } Lamp { c 0 0 1 } ]\n"
      "  PROTO InBody [] { WorldInfo {} }\n}\n"
      "DEF S Script { field SFNode me USE S eventIn SFTime t url \"x.js\" }\n"
      "DEF A Group {}\n"
      "USE A\n"
      "# trailing comment\n";
  auto p1 = test::parse(in);
  ASSERT_FALSE(p1.sink.hasErrors()) << p1.all();
  std::string w1 = writeVrml(*p1.scene);
  auto p2 = test::parse(w1);
  ASSERT_FALSE(p2.sink.hasErrors()) << p2.all() << w1;
  std::string why;
  EXPECT_TRUE(scenesEqual(*p1.scene, *p2.scene, &why, CompareOptions{true})) << why << "\n" << w1;
  std::string w2 = writeVrml(*p2.scene);
  EXPECT_EQ(w1, w2);
  EXPECT_NE(w1.find("# about the children\n  children ["), std::string::npos) << w1;
  EXPECT_NE(w1.find("# trailing comment\n"), std::string::npos);
}

TEST(Writer, SharedNodesWithoutNamesGetOne) {
  Scene s;
  Node* box = s.newNode(builtinNodeType("Box"));
  Node* a = s.newNode(builtinNodeType("Shape"));
  a->set("geometry", FieldValue::ofNodes(FieldType::SFNode, {box}));
  Node* b = s.newNode(builtinNodeType("Shape"));
  b->set("geometry", FieldValue::ofNodes(FieldType::SFNode, {box}));
  s.root.statements.push_back({Statement::Kind::kNode, a, nullptr, nullptr});
  s.root.statements.push_back({Statement::Kind::kNode, b, nullptr, nullptr});
  std::string out = writeVrml(s);
  EXPECT_NE(out.find("geometry DEF _Shared1 Box {}"), std::string::npos) << out;
  EXPECT_NE(out.find("geometry USE _Shared1"), std::string::npos) << out;
  auto p = test::parse(out);
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  auto roots = p.scene->root.rootNodes();
  EXPECT_EQ(roots[0]->child("geometry"), roots[1]->child("geometry"));
}

TEST(Writer, CompareDetectsDifferences) {
  auto a = test::parse("#VRML V2.0 utf8\nTransform { translation 1 2 3 }\n");
  auto b = test::parse("#VRML V2.0 utf8\nTransform { translation 1 2 3.0001 }\n");
  auto c = test::parse("#VRML V2.0 utf8\nDEF X Group {} USE X\n");
  auto d = test::parse("#VRML V2.0 utf8\nDEF X Group {} DEF X Group {}\n");
  std::string why;
  EXPECT_FALSE(scenesEqual(*a.scene, *b.scene, &why));
  EXPECT_NE(why.find("values differ"), std::string::npos) << why;
  why.clear();
  EXPECT_FALSE(scenesEqual(*c.scene, *d.scene, &why));
  EXPECT_NE(why.find("sharing differs"), std::string::npos) << why;
}

}  // namespace
}  // namespace iface
