#include "iface/scene/field.h"

#include <gtest/gtest.h>

namespace iface {
namespace {

TEST(FieldTypes, NamesRoundTrip) {
  for (int i = 0; i < kFieldTypeCount; ++i) {
    FieldType t = static_cast<FieldType>(i);
    auto back = fieldTypeFromName(fieldTypeName(t));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, t);
  }
  EXPECT_FALSE(fieldTypeFromName("SFDouble").has_value());
}

TEST(FieldTypes, SingleAndMulti) {
  EXPECT_EQ(singleType(FieldType::MFVec3f), FieldType::SFVec3f);
  EXPECT_EQ(multiType(FieldType::SFRotation), FieldType::MFRotation);
  EXPECT_TRUE(isMultiValued(FieldType::MFNode));
  EXPECT_FALSE(isMultiValued(FieldType::SFImage));
  EXPECT_EQ(componentsPerElement(FieldType::MFRotation), 4);
  EXPECT_EQ(componentsPerElement(FieldType::SFVec2f), 2);
  EXPECT_EQ(storageOf(FieldType::SFTime), Storage::kDouble);
  EXPECT_EQ(storageOf(FieldType::SFBool), Storage::kInt);
}

TEST(FieldValue, DefaultsAndCounts) {
  FieldValue v(FieldType::SFVec3f);
  EXPECT_EQ(v.floats().size(), 3u);
  EXPECT_EQ(v.elementCount(), 1u);
  FieldValue m = FieldValue::ofFloats(FieldType::MFVec2f, {1, 2, 3, 4, 5, 6});
  EXPECT_EQ(m.elementCount(), 3u);
  FieldValue n(FieldType::SFNode);
  EXPECT_EQ(n.asNode(), nullptr);
}

TEST(FieldValue, SameScalarsIsExact) {
  FieldValue a = FieldValue::ofFloats(FieldType::SFFloat, {0.0f});
  FieldValue b = FieldValue::ofFloats(FieldType::SFFloat, {-0.0f});
  EXPECT_FALSE(a.sameScalars(b));  // the sign of zero is kept
  EXPECT_TRUE(a.sameScalars(FieldValue::ofFloats(FieldType::SFFloat, {0.0f})));
  EXPECT_FALSE(a.sameScalars(FieldValue::ofFloats(FieldType::MFFloat, {0.0f})));
}

}  // namespace
}  // namespace iface
