// The built-in node table: generated from vrml97-nodes.tsv; checked here against hand-picked
// values of clause 6 and against the table text itself.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "iface/scene/node.h"
#include "support/test_support.h"

namespace iface {
namespace {

TEST(NodeTable, Has54StandardNodes) {
  EXPECT_EQ(builtinNodeTypes().size(), 54u);
  for (const char* n : {"Anchor", "Appearance", "AudioClip", "Background", "Billboard", "Box", "Collision", "Color",
                        "ColorInterpolator", "Cone", "Coordinate", "CoordinateInterpolator", "Cylinder",
                        "CylinderSensor", "DirectionalLight", "ElevationGrid", "Extrusion", "Fog", "FontStyle", "Group",
                        "ImageTexture", "IndexedFaceSet", "IndexedLineSet", "Inline", "LOD", "Material", "MovieTexture",
                        "NavigationInfo", "Normal", "NormalInterpolator", "OrientationInterpolator", "PixelTexture",
                        "PlaneSensor", "PointLight", "PointSet", "PositionInterpolator", "ProximitySensor",
                        "ScalarInterpolator", "Script", "Shape", "Sound", "Sphere", "SphereSensor", "SpotLight",
                        "Switch", "Text", "TextureCoordinate", "TextureTransform", "TimeSensor", "TouchSensor",
                        "Transform", "Viewpoint", "VisibilitySensor", "WorldInfo"})
    EXPECT_NE(builtinNodeType(n), nullptr) << n;
  EXPECT_EQ(builtinNodeType("Separator"), nullptr);  // VRML 1.0
}

TEST(NodeTable, DefaultsFromClause6) {
  const NodeType* t = builtinNodeType("Transform");
  ASSERT_NE(t, nullptr);
  const FieldDecl& scale = t->fields[static_cast<std::size_t>(t->find("scale"))];
  EXPECT_EQ(scale.type, FieldType::SFVec3f);
  EXPECT_EQ(scale.access, Access::kExposedField);
  EXPECT_EQ(scale.default_value.floats(), (std::vector<float>{1, 1, 1}));
  const FieldDecl& rot = t->fields[static_cast<std::size_t>(t->find("rotation"))];
  EXPECT_EQ(rot.default_value.floats(), (std::vector<float>{0, 0, 1, 0}));
  EXPECT_EQ(t->fields[static_cast<std::size_t>(t->find("bboxSize"))].default_value.floats(),
            (std::vector<float>{-1, -1, -1}));

  const NodeType* m = builtinNodeType("Material");
  EXPECT_EQ(m->fields[static_cast<std::size_t>(m->find("diffuseColor"))].default_value.floats(),
            (std::vector<float>{0.8f, 0.8f, 0.8f}));
  EXPECT_FLOAT_EQ(m->fields[static_cast<std::size_t>(m->find("ambientIntensity"))].default_value.asFloat(), 0.2f);

  const NodeType* nav = builtinNodeType("NavigationInfo");
  EXPECT_EQ(nav->fields[static_cast<std::size_t>(nav->find("type"))].default_value.strings(),
            (std::vector<std::string>{"WALK", "ANY"}));
  const NodeType* eg = builtinNodeType("ElevationGrid");
  EXPECT_EQ(eg->fields[static_cast<std::size_t>(eg->find("xSpacing"))].default_value.asFloat(), 1.0f);
  const NodeType* ex = builtinNodeType("Extrusion");
  EXPECT_EQ(ex->fields[static_cast<std::size_t>(ex->find("crossSection"))].default_value.elementCount(), 5u);
  const NodeType* ifs = builtinNodeType("IndexedFaceSet");
  EXPECT_TRUE(ifs->fields[static_cast<std::size_t>(ifs->find("solid"))].default_value.asBool());
  EXPECT_EQ(ifs->fields[static_cast<std::size_t>(ifs->find("coordIndex"))].access, Access::kField);
  EXPECT_EQ(ifs->fields[static_cast<std::size_t>(ifs->find("set_coordIndex"))].access, Access::kEventIn);
  const NodeType* ts = builtinNodeType("TimeSensor");
  EXPECT_EQ(ts->fields[static_cast<std::size_t>(ts->find("cycleInterval"))].default_value.asTime(), 1.0);
  const NodeType* pt = builtinNodeType("PixelTexture");
  EXPECT_EQ(pt->fields[static_cast<std::size_t>(pt->find("image"))].default_value.ints(), (std::vector<int>{0, 0, 0}));
  const NodeType* fs = builtinNodeType("FontStyle");
  EXPECT_EQ(fs->fields[static_cast<std::size_t>(fs->find("justify"))].default_value.strings(),
            (std::vector<std::string>{"BEGIN"}));
}

TEST(NodeTable, EventAliases) {
  const NodeType* t = builtinNodeType("Transform");
  int tr = t->find("translation");
  EXPECT_EQ(t->findEventIn("set_translation"), tr);
  EXPECT_EQ(t->findEventOut("translation_changed"), tr);
  EXPECT_EQ(t->findEventIn("translation"), tr);
  EXPECT_EQ(t->findEventIn("bboxCenter"), -1);  // a field: no events
  const NodeType* ts = builtinNodeType("TimeSensor");
  EXPECT_GE(ts->findEventOut("fraction_changed"), 0);
  EXPECT_EQ(ts->findEventOut("fraction"), -1);  // not an exposedField: no alias
}

TEST(NodeTable, NodeClasses) {
  EXPECT_EQ(builtinNodeType("Box")->node_class, kClassGeometry);
  EXPECT_EQ(builtinNodeType("Transform")->node_class, kClassChild);
  EXPECT_EQ(builtinNodeType("MovieTexture")->node_class, kClassTexture | kClassAudioSource);
  const NodeType* shape = builtinNodeType("Shape");
  EXPECT_EQ(shape->fields[static_cast<std::size_t>(shape->find("geometry"))].accepts, kClassGeometry);
}

// Every row of the table becomes exactly one field of the right type and access.
TEST(NodeTable, MatchesTheTableText) {
  std::ifstream in(test::sourceDir() + "/src/iface/scene/vrml97-nodes.tsv");
  ASSERT_TRUE(in);
  std::string line;
  std::getline(in, line);
  int rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string node, access, type, name;
    std::getline(ss, node, '\t');
    std::getline(ss, access, '\t');
    std::getline(ss, type, '\t');
    std::getline(ss, name, '\t');
    const NodeType* t = builtinNodeType(node);
    ASSERT_NE(t, nullptr) << node;
    int i = t->find(name);
    ASSERT_GE(i, 0) << node << "." << name;
    EXPECT_EQ(fieldTypeName(t->fields[static_cast<std::size_t>(i)].type), type) << node << "." << name;
    EXPECT_EQ(accessName(t->fields[static_cast<std::size_t>(i)].access), access) << node << "." << name;
    ++rows;
  }
  EXPECT_EQ(rows, 312);
  std::size_t total = 0;
  for (const NodeType* t : builtinNodeTypes()) total += t->fields.size();
  EXPECT_EQ(total, 312u);
}

// The repository's copy of the table is the shared reference copy, unchanged.
TEST(NodeTable, SameAsSharedSpecTable) {
  IFACE_REQUIRE_SHARED();
  std::string mine = test::readText(test::sourceDir() + "/src/iface/scene/vrml97-nodes.tsv");
  std::string ref = test::readText(test::sharedDir() + "/spec/vrml97-nodes.tsv");
  EXPECT_EQ(mine, ref);
}

}  // namespace
}  // namespace iface
