#include "iface/scene/field.h"

#include <array>
#include <cstring>

namespace iface {

namespace {
constexpr std::array<std::string_view, kFieldTypeCount> kTypeNames = {
    "SFBool", "SFColor", "SFFloat", "SFImage", "SFInt32", "SFNode", "SFRotation",
    "SFString", "SFTime", "SFVec2f", "SFVec3f", "MFColor", "MFFloat", "MFInt32",
    "MFNode", "MFRotation", "MFString", "MFTime", "MFVec2f", "MFVec3f"};
}

std::string_view fieldTypeName(FieldType t) { return kTypeNames[static_cast<int>(t)]; }

std::optional<FieldType> fieldTypeFromName(std::string_view name) {
  for (int i = 0; i < kFieldTypeCount; ++i)
    if (kTypeNames[i] == name) return static_cast<FieldType>(i);
  return std::nullopt;
}

std::string_view accessName(Access a) {
  switch (a) {
    case Access::kField: return "field";
    case Access::kExposedField: return "exposedField";
    case Access::kEventIn: return "eventIn";
    case Access::kEventOut: return "eventOut";
  }
  return "field";
}

bool isMultiValued(FieldType t) { return static_cast<int>(t) >= static_cast<int>(FieldType::MFColor); }

FieldType singleType(FieldType t) {
  switch (t) {
    case FieldType::MFColor: return FieldType::SFColor;
    case FieldType::MFFloat: return FieldType::SFFloat;
    case FieldType::MFInt32: return FieldType::SFInt32;
    case FieldType::MFNode: return FieldType::SFNode;
    case FieldType::MFRotation: return FieldType::SFRotation;
    case FieldType::MFString: return FieldType::SFString;
    case FieldType::MFTime: return FieldType::SFTime;
    case FieldType::MFVec2f: return FieldType::SFVec2f;
    case FieldType::MFVec3f: return FieldType::SFVec3f;
    default: return t;
  }
}

FieldType multiType(FieldType t) {
  switch (t) {
    case FieldType::SFColor: return FieldType::MFColor;
    case FieldType::SFFloat: return FieldType::MFFloat;
    case FieldType::SFInt32: return FieldType::MFInt32;
    case FieldType::SFNode: return FieldType::MFNode;
    case FieldType::SFRotation: return FieldType::MFRotation;
    case FieldType::SFString: return FieldType::MFString;
    case FieldType::SFTime: return FieldType::MFTime;
    case FieldType::SFVec2f: return FieldType::MFVec2f;
    case FieldType::SFVec3f: return FieldType::MFVec3f;
    default: return t;
  }
}

int componentsPerElement(FieldType t) {
  switch (singleType(t)) {
    case FieldType::SFColor:
    case FieldType::SFVec3f: return 3;
    case FieldType::SFVec2f: return 2;
    case FieldType::SFRotation: return 4;
    default: return 1;
  }
}

Storage storageOf(FieldType t) {
  switch (singleType(t)) {
    case FieldType::SFColor:
    case FieldType::SFFloat:
    case FieldType::SFRotation:
    case FieldType::SFVec2f:
    case FieldType::SFVec3f: return Storage::kFloat;
    case FieldType::SFTime: return Storage::kDouble;
    case FieldType::SFBool:
    case FieldType::SFInt32:
    case FieldType::SFImage: return Storage::kInt;
    case FieldType::SFString: return Storage::kString;
    case FieldType::SFNode: return Storage::kNode;
    default: return Storage::kInt;
  }
}

FieldValue::FieldValue(FieldType t) : type_(t) {
  switch (storageOf(t)) {
    case Storage::kFloat: data_.emplace<std::vector<float>>(); break;
    case Storage::kDouble: data_.emplace<std::vector<double>>(); break;
    case Storage::kInt: data_.emplace<std::vector<std::int32_t>>(); break;
    case Storage::kString: data_.emplace<std::vector<std::string>>(); break;
    case Storage::kNode: data_.emplace<std::vector<Node*>>(); break;
  }
  // SF values always hold one element (zeros, "", NULL); SFImage holds "0 0 0".
  if (!isMultiValued(t)) {
    switch (storageOf(t)) {
      case Storage::kFloat: floats().assign(componentsPerElement(t), 0.0f); break;
      case Storage::kDouble: doubles().assign(1, 0.0); break;
      case Storage::kInt: ints().assign(t == FieldType::SFImage ? 3 : 1, 0); break;
      case Storage::kString: strings().assign(1, std::string()); break;
      case Storage::kNode: nodes().assign(1, nullptr); break;
    }
  }
}

std::size_t FieldValue::elementCount() const {
  if (!isMultiValued(type_)) return 1;
  switch (storage()) {
    case Storage::kFloat: return floats().size() / componentsPerElement(type_);
    case Storage::kDouble: return doubles().size();
    case Storage::kInt: return ints().size();
    case Storage::kString: return strings().size();
    case Storage::kNode: return nodes().size();
  }
  return 0;
}

FieldValue FieldValue::ofBool(bool b) {
  FieldValue v(FieldType::SFBool);
  v.ints()[0] = b ? 1 : 0;
  return v;
}
FieldValue FieldValue::ofFloats(FieldType t, std::vector<float> f) {
  FieldValue v(t);
  v.floats() = std::move(f);
  return v;
}
FieldValue FieldValue::ofDoubles(FieldType t, std::vector<double> d) {
  FieldValue v(t);
  v.doubles() = std::move(d);
  return v;
}
FieldValue FieldValue::ofInts(FieldType t, std::vector<std::int32_t> i) {
  FieldValue v(t);
  v.ints() = std::move(i);
  return v;
}
FieldValue FieldValue::ofStrings(FieldType t, std::vector<std::string> s) {
  FieldValue v(t);
  v.strings() = std::move(s);
  return v;
}
FieldValue FieldValue::ofNodes(FieldType t, std::vector<Node*> n) {
  FieldValue v(t);
  v.nodes() = std::move(n);
  return v;
}

bool FieldValue::sameScalars(const FieldValue& o) const {
  if (type_ != o.type_) return false;
  switch (storage()) {
    case Storage::kFloat: {
      // Bitwise, so that -0 and 0 are told apart: the writer must keep the sign.
      const auto& a = floats();
      const auto& b = o.floats();
      return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    }
    case Storage::kDouble: {
      const auto& a = doubles();
      const auto& b = o.doubles();
      return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
    }
    case Storage::kInt: return ints() == o.ints();
    case Storage::kString: return strings() == o.strings();
    case Storage::kNode: return nodes() == o.nodes();
  }
  return false;
}

}  // namespace iface
