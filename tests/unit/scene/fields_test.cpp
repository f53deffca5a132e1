// Typed field access (iface/scene/field_key.h, keys generated from vrml97-nodes.tsv) and the
// report of Node::value for a name the node's type does not have.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "iface/scene/field_key.h"
#include "iface/scene/node.h"
#include "iface/scene/node_fields.h"

namespace iface {
namespace {

TEST(FieldKeys, AgreeWithTheSpec) {
  // Clause 6.23: IndexedFaceSet has "field MFInt32 coordIndex []" and "field SFBool ccw TRUE";
  // clause 6.52: Transform has "exposedField SFVec3f translation 0 0 0".
  static_assert(fields::IndexedFaceSet::coordIndex.type == FieldType::MFInt32);
  static_assert(fields::IndexedFaceSet::ccw.type == FieldType::SFBool);
  static_assert(fields::Transform::translation.type == FieldType::SFVec3f);
  // Each key's index is the field's place in the runtime table built from the same rows.
  for (const FieldKey& k : {fields::IndexedFaceSet::coordIndex, fields::IndexedFaceSet::ccw,
                            fields::Transform::translation, fields::ImageTexture::url, fields::AudioClip::url}) {
    const NodeType* t = builtinNodeType(std::string(k.node_type));
    ASSERT_NE(t, nullptr) << k.node_type;
    EXPECT_EQ(t->find(k.name), static_cast<int>(k.index)) << k.node_type << "." << k.name;
    EXPECT_EQ(t->fields[k.index].type, k.type) << k.node_type << "." << k.name;
  }
}

TEST(FieldKeys, ReadWrittenValuesAndDefaults) {
  Scene scene;
  Node* ifs = scene.newNode(builtinNodeType("IndexedFaceSet"));
  ASSERT_TRUE(ifs->set("coordIndex", FieldValue::ofInts(FieldType::MFInt32, {0, 1, 2, -1})));
  EXPECT_EQ(fieldValue(*ifs, fields::IndexedFaceSet::coordIndex).ints(), (std::vector<int>{0, 1, 2, -1}));
  EXPECT_TRUE(fieldValue(*ifs, fields::IndexedFaceSet::ccw).asBool());  // the default, TRUE
  Node* tr = scene.newNode(builtinNodeType("Transform"));
  EXPECT_EQ(fieldValue(*tr, fields::Transform::scale).floats(), (std::vector<float>{1, 1, 1}));
}

TEST(NodeValue, AnUnknownNameIsReportedNotSilent) {
  std::vector<std::pair<std::string, std::string>> calls;
  UnknownFieldHandler previous = setUnknownFieldHandler([&](std::string_view type, std::string_view field) {
    calls.emplace_back(std::string(type), std::string(field));
  });
  Scene scene;
  Node* ifs = scene.newNode(builtinNodeType("IndexedFaceSet"));
  const FieldValue& none = ifs->value("coordIndx");
  EXPECT_EQ(none.type(), FieldType::SFBool);  // the empty value (an SFBool FALSE), not a field
  EXPECT_FALSE(none.asBool());
  EXPECT_TRUE(ifs->value("coordIndex").ints().empty());  // a real field, unset: no report
  setUnknownFieldHandler(std::move(previous));
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_EQ(calls[0], (std::pair<std::string, std::string>{"IndexedFaceSet", "coordIndx"}));
}

}  // namespace
}  // namespace iface
