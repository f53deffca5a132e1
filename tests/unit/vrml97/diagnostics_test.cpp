// Every diagnostic the reader gives, with its exact line and column (counted by hand).
#include <gtest/gtest.h>

#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

using test::kHeader;
using test::parse;
using ::testing::ElementsAre;

std::vector<std::string> errorsOf(const std::string& body) { return parse(std::string(kHeader) + body).errors(); }

TEST(Diagnostics, UnknownNodeTypeWithSuggestion) {
  EXPECT_THAT(errorsOf("Group { children [ Tranform {} ] }\n"),
              ElementsAre("2:20: error: unknown node type 'Tranform' (did you mean 'Transform'?)"));
}

TEST(Diagnostics, EveryUnknownNodeInsideAnUnknownNodeIsReported) {
  EXPECT_THAT(errorsOf("Foo {\n  kids [ Bar { x 1 } DEF Q Baz {} ]\n}\nGroup { children USE Q }\n"),
              ElementsAre("2:1: error: unknown node type 'Foo' (did you mean 'Fog'?)",
                          "3:10: error: unknown node type 'Bar'", "3:28: error: unknown node type 'Baz'"));
}

TEST(Diagnostics, UnknownFieldWithSuggestion) {
  EXPECT_THAT(errorsOf("Shape {\n  apperance Appearance {}\n}\n"),
              ElementsAre("3:3: error: unknown field 'apperance' in Shape (did you mean 'appearance'?)"));
}

TEST(Diagnostics, SeveralErrorsPerFile) {
  EXPECT_THAT(errorsOf("Transform { translation 0 0 children [] }\nMaterial { diffColor 1 0 0 }\n"),
              ElementsAre("2:29: error: expected a number for SFVec3f field 'translation', found 'children'",
                          "3:12: error: unknown field 'diffColor' in Material (did you mean 'diffuseColor'?)",
                          "3:1: error: Material node is not allowed as a top-level node: expected a child node "
                          "(grouping, Shape, light, sensor, interpolator, Script, ...)"));
}

TEST(Diagnostics, WrongValueTypes) {
  EXPECT_THAT(errorsOf("IndexedFaceSet { solid 1 }\n"),
              ::testing::Contains("2:24: error: expected TRUE or FALSE for SFBool field 'solid', found '1'"));
  EXPECT_THAT(errorsOf("Group { children [ Shape { geometry Box { size 1 1 x } } ] }\n"),
              ElementsAre("2:52: error: expected a number for SFVec3f field 'size', found 'x'"));
  EXPECT_THAT(errorsOf("Switch { whichChoice 1.5 }\n"), ElementsAre("2:22: error: malformed integer '1.5'"));
  EXPECT_THAT(errorsOf("WorldInfo { title 3 }\n"),
              ElementsAre("2:19: error: expected a string for SFString field 'title', found '3'"));
  EXPECT_THAT(errorsOf("Transform { scale 1 2.3.4 1 }\n"), ElementsAre("2:21: error: malformed number '2.3.4'"));
  EXPECT_THAT(errorsOf("Transform { scale 1 1e99 1 }\n"),
              ElementsAre("2:21: error: number '1e99' is out of range for a 32-bit float"));
  EXPECT_THAT(errorsOf("Switch { whichChoice 99999999999 }\n"),
              ElementsAre("2:22: error: integer '99999999999' is out of the 32-bit range"));
}

TEST(Diagnostics, MfArrayErrors) {
  EXPECT_THAT(errorsOf("Shape { geometry PointSet { coord Coordinate { point [ 1 2 3 4 ] } } }\n"),
              ElementsAre("2:54: error: MFVec3f field 'point' has 4 numbers, not a multiple of 3"));
  EXPECT_THAT(errorsOf("Shape { geometry IndexedFaceSet { coordIndex [ 0 1 TRUE ] } }\n"),
              ElementsAre("2:52: error: expected an integer or ']' in MFInt32 field 'coordIndex', found 'TRUE'"));
  EXPECT_THAT(errorsOf("WorldInfo { info [ \"a\" 1 ] }\n"),
              ElementsAre("2:24: error: expected a string or ']' in MFString field 'info', found '1'"));
}

TEST(Diagnostics, NodeNotAllowedInField) {
  EXPECT_THAT(errorsOf("Shape { geometry Material {} }\n"),
              ElementsAre("2:18: error: Material node is not allowed in field 'geometry' of Shape: expected a geometry node"));
  EXPECT_THAT(errorsOf("Group { children [ Coordinate {} ] }\n"),
              ElementsAre("2:20: error: Coordinate node is not allowed in field 'children' of Group: expected a child "
                          "node (grouping, Shape, light, sensor, interpolator, Script, ...)"));
}

TEST(Diagnostics, UseAndRouteNamingNoDef) {
  EXPECT_THAT(errorsOf("Group { children USE Nope }\n"),
              ElementsAre("2:22: error: USE 'Nope' names no node DEF'd before it"));
  EXPECT_THAT(errorsOf("DEF T TimeSensor {}\nROUTE T.fraction_changed TO Missing.set_fraction\n"),
              ElementsAre("3:29: error: ROUTE names node 'Missing', which no DEF before it names"));
}

TEST(Diagnostics, RouteEventsAndTypes) {
  EXPECT_THAT(errorsOf("DEF T TimeSensor {}\nDEF X Transform {}\nROUTE T.fraction TO X.set_translation\n"),
              ElementsAre("4:7: error: TimeSensor 'T' has no eventOut 'fraction' (did you mean 'fraction_changed'?)"));
  EXPECT_THAT(errorsOf("DEF T TimeSensor {}\nDEF X Transform {}\nROUTE T.fraction_changed TO X.set_translation\n"),
              ElementsAre("4:1: error: ROUTE connects SFFloat eventOut T.fraction_changed to SFVec3f eventIn "
                          "X.set_translation (the types must be the same, clause 4.10.2)"));
  EXPECT_THAT(errorsOf("DEF T TimeSensor {}\nDEF X Transform {}\nROUTE T.isActive TO X.bboxCenter\n"),
              ElementsAre("4:21: error: Transform 'X' has no eventIn 'bboxCenter' ('bboxCenter' is field, which "
                          "receives no events)"));
}

TEST(Diagnostics, UseCycleIsAnError) {
  EXPECT_THAT(errorsOf("DEF G Group { children [ Group { children USE G } ] }\n"),
              ElementsAre("2:47: error: USE 'G' inside the node it names makes the scene graph a cycle"));
}

TEST(Diagnostics, ProtoChecks) {
  EXPECT_THAT(errorsOf("Group { children IS foo }\n"),
              ElementsAre("2:9: error: 'children IS foo' outside a PROTO definition (IS is only allowed in PROTO bodies)"));
  EXPECT_THAT(errorsOf("PROTO P [ field SFBool b TRUE ] { Group { children IS b } }\n"),
              ElementsAre("2:55: error: type mismatch: 'children' is MFNode but P.b is SFBool"));
  EXPECT_THAT(errorsOf("PROTO P [ eventIn SFVec3f e ] { Group { bboxCenter IS e } }\n"),
              ElementsAre("2:55: error: 'bboxCenter' (field) cannot be IS'd to P.e (eventIn)"));
  EXPECT_THAT(errorsOf("PROTO P [ field SFBool b TRUE ] { Group { children IS c } }\n"),
              ElementsAre("2:55: error: PROTO P has no interface field or event 'c'"));
  EXPECT_THAT(errorsOf("PROTO P [ exposedField SFBool b TRUE eventIn SFBool set_b ] { Group {} }\n"),
              ElementsAre("2:38: error: eventIn 'set_b' conflicts with exposedField 'b' of PROTO P (declared at line 2)"));
  EXPECT_THAT(errorsOf("PROTO P [ eventIn SFBool e TRUE ] { Group {} }\n"),
              ElementsAre("2:28: error: eventIn 'e' of P cannot have a value"));
  EXPECT_THAT(errorsOf("PROTO P [] { }\n"), ElementsAre("2:12: error: PROTO P has no node in its body (clause 4.8.1)"));
  EXPECT_THAT(errorsOf("PROTO P [ field SFNode a Group { children [ DEF G Group {} ] } field SFNode b USE G ] { Group {} }\n"),
              ElementsAre("2:83: error: USE 'G' names no node DEF'd before it in this PROTO body or default value "
                          "(each has its own DEF names)"));
  // A PROTO body has its own DEF names: outside nodes are not visible inside.
  EXPECT_THAT(errorsOf("DEF Out Group {}\nPROTO P [] { Group { children USE Out } }\n"),
              ElementsAre("3:35: error: USE 'Out' names no node DEF'd before it in this PROTO body or default value "
                          "(each has its own DEF names)"));
}

TEST(Diagnostics, EventsCannotTakeValues) {
  EXPECT_THAT(errorsOf("Shape { geometry IndexedFaceSet { set_coordIndex [ 0 1 2 ] } }\n"),
              ElementsAre("2:35: error: 'set_coordIndex' of IndexedFaceSet is an eventIn: it cannot be given a value "
                          "(only fields and exposedFields can)"));
  EXPECT_THAT(errorsOf("Group { set_children [ Group {} ] }\n"),
              ElementsAre("2:9: error: 'set_children' is the eventIn of exposedField 'children' of Group: it cannot "
                          "be given a value (write 'children' instead)"));
}

TEST(Diagnostics, ScriptChecks) {
  EXPECT_THAT(errorsOf("Script { exposedField SFBool v TRUE }\n"),
              ElementsAre("2:10: error: Script nodes cannot declare exposedFields (clause 6.40); use a field with an "
                          "eventIn and eventOut"));
  EXPECT_THAT(errorsOf("Group { field SFBool v TRUE }\n"),
              ElementsAre("2:9: error: 'field' declarations are only allowed in Script nodes and PROTO interfaces"));
  EXPECT_THAT(errorsOf("Script { eventIn SFBool x eventOut SFBool x }\n"),
              ElementsAre("2:27: error: eventOut 'x' conflicts with eventIn 'x' of Script (declared at line 2)"));
}

TEST(Diagnostics, UnclosedThings) {
  EXPECT_THAT(errorsOf("Group {\n  children [ Shape {} \n"),
              ElementsAre("3:12: error: '[' of field 'children' is not closed: missing ']' before the end of the file",
                          "2:1: error: node 'Group' is not closed: missing '}' before the end of the file"));
  EXPECT_THAT(errorsOf("WorldInfo { title \"abc }\n"),
              ElementsAre("2:19: error: string is not closed: missing '\"' before the end of the file",
                          "2:1: error: node 'WorldInfo' is not closed: missing '}' before the end of the file"));
}

TEST(Diagnostics, StrayTokensAtTopLevel) {
  EXPECT_THAT(errorsOf("} 12 3\nGroup {}\n"),
              ElementsAre("2:1: error: unexpected '}' (no node or PROTO is open)",
                          "2:3: error: expected a node, PROTO, EXTERNPROTO or ROUTE statement, found '12'"));
  EXPECT_THAT(errorsOf("IMPORT A.b AS c\n"), ElementsAre("2:1: error: 'IMPORT' is an X3D statement, not part of VRML97"));
}

TEST(Diagnostics, OtherFormatsAreNamed) {
  auto v1 = parse("#VRML V1.0 ascii\nSeparator {}\n");
  EXPECT_THAT(v1.errors(), ElementsAre("1:1: error: this is a VRML 1.0 file ('#VRML V1.0' header); only VRML97 (VRML 2.0) "
                                       "is supported"));
  auto x3d = parse("#X3D V3.0 utf8\nPROFILE Immersive\n");
  EXPECT_THAT(x3d.errors(),
              ElementsAre("1:1: error: this is an X3D file (classic VRML encoding, '#X3D V3.0 ut' header), not VRML97"));
  auto bad = parse("#VRML V2.0\n");
  EXPECT_THAT(bad.errors(), ElementsAre("1:1: error: invalid VRML97 header '#VRML V2.0': expected '#VRML V2.0 utf8'"));
}

TEST(Diagnostics, DuplicateDefIsAWarning) {
  auto p = parse(std::string(kHeader) + "DEF A Group {}\nDEF A Group {}\n");
  EXPECT_FALSE(p.sink.hasErrors());
  EXPECT_THAT(p.lines(), ElementsAre("3:5: warning: 'A' is DEF'd again (first at line 2); USE refers to the nearest DEF "
                                     "before it"));
}

TEST(Diagnostics, SFImagePixelCount) {
  EXPECT_THAT(errorsOf("Shape { appearance Appearance { texture PixelTexture { image 2 2 1 0 0 0 } } }\n"),
              ElementsAre("2:74: error: SFImage field 'image' has 3 pixels, expected 4 (2x2)"));
  EXPECT_THAT(errorsOf("Shape { appearance Appearance { texture PixelTexture { image 2 2 7 0 0 0 0 } } }\n"),
              ::testing::Contains("2:62: error: SFImage field 'image': width and height must be >= 0 and components 0 to 4 "
                                  "(clause 5.5)"));
}

}  // namespace
}  // namespace iface
