// VRML97 field types and values (ISO/IEC 14772-1 clause 5).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace iface {

class Node;

enum class FieldType : std::uint8_t {
  SFBool, SFColor, SFFloat, SFImage, SFInt32, SFNode, SFRotation, SFString, SFTime, SFVec2f, SFVec3f,
  MFColor, MFFloat, MFInt32, MFNode, MFRotation, MFString, MFTime, MFVec2f, MFVec3f,
};
inline constexpr int kFieldTypeCount = 20;

// Access types of clause 4.7 (field, exposedField, eventIn, eventOut).
enum class Access : std::uint8_t { kField, kExposedField, kEventIn, kEventOut };

std::string_view fieldTypeName(FieldType t);
std::optional<FieldType> fieldTypeFromName(std::string_view name);
std::string_view accessName(Access a);

bool isMultiValued(FieldType t);
// The single-valued type of an MF type (and the type itself for SF types; SFImage stays SFImage).
FieldType singleType(FieldType t);
// The MF type of an SF type (SFImage has none: returns SFImage).
FieldType multiType(FieldType t);
// Scalars per element: SFVec3f 3, SFRotation 4, SFFloat 1, SFInt32 1, ... (SFImage: 1 per int).
int componentsPerElement(FieldType t);

// How a type's values are stored.
enum class Storage : std::uint8_t { kFloat, kDouble, kInt, kString, kNode };
Storage storageOf(FieldType t);

// A typed field value. Numbers are stored as the spec types them: float for SFFloat-based types,
// double for SFTime, int32 for SFInt32/SFBool/SFImage. MF values are flat arrays of scalars
// (MFVec3f [x0 y0 z0 x1 ...]) so large meshes cost nothing beyond their numbers.
// SFImage is stored as its int list: width, height, components, then width*height pixels.
// SFNode holds exactly one entry (nullptr for NULL); MFNode holds no nullptrs.
class FieldValue {
 public:
  FieldValue() : FieldValue(FieldType::SFBool) {}
  explicit FieldValue(FieldType t);

  FieldType type() const { return type_; }
  Storage storage() const { return storageOf(type_); }

  std::vector<float>& floats() { return std::get<std::vector<float>>(data_); }
  std::vector<double>& doubles() { return std::get<std::vector<double>>(data_); }
  std::vector<std::int32_t>& ints() { return std::get<std::vector<std::int32_t>>(data_); }
  std::vector<std::string>& strings() { return std::get<std::vector<std::string>>(data_); }
  std::vector<Node*>& nodes() { return std::get<std::vector<Node*>>(data_); }
  // The readers give an empty list when the value holds another kind: a field read from a node
  // that does not have it (an unresolved EXTERNPROTO instance standing where a Material or a
  // Coordinate is expected, clause 4.9.3) reads as empty instead of throwing out of an exporter.
  const std::vector<float>& floats() const { return read<std::vector<float>>(); }
  const std::vector<double>& doubles() const { return read<std::vector<double>>(); }
  const std::vector<std::int32_t>& ints() const { return read<std::vector<std::int32_t>>(); }
  const std::vector<std::string>& strings() const { return read<std::vector<std::string>>(); }
  const std::vector<Node*>& nodes() const { return read<std::vector<Node*>>(); }

  // Number of elements: MFVec3f with 6 floats has 2; SF types have 1 (SFImage: 1).
  std::size_t elementCount() const;

  // Convenience readers for single values; an empty or mismatched value reads as 0 / "" / false.
  bool asBool() const { return !ints().empty() && ints()[0] != 0; }
  float asFloat() const { return floats().empty() ? 0.0f : floats()[0]; }
  std::int32_t asInt() const { return ints().empty() ? 0 : ints()[0]; }
  double asTime() const { return doubles().empty() ? 0.0 : doubles()[0]; }
  const std::string& asString() const {
    static const std::string kNone;
    return strings().empty() ? kNone : strings()[0];
  }
  Node* asNode() const { return nodes().empty() ? nullptr : nodes()[0]; }

  // Constructors for code that builds scenes.
  static FieldValue ofBool(bool b);
  static FieldValue ofFloats(FieldType t, std::vector<float> v);
  static FieldValue ofDoubles(FieldType t, std::vector<double> v);
  static FieldValue ofInts(FieldType t, std::vector<std::int32_t> v);
  static FieldValue ofStrings(FieldType t, std::vector<std::string> v);
  static FieldValue ofNodes(FieldType t, std::vector<Node*> v);

  // Scalar equality: numbers compare by exact value (the writer round-trips them exactly);
  // nodes compare by identity. Scene comparison (scene_compare.h) compares node values deeply.
  bool sameScalars(const FieldValue& other) const;

 private:
  template <class V>
  const V& read() const {
    static const V kNone;
    const V* v = std::get_if<V>(&data_);
    return v ? *v : kNone;
  }
  FieldType type_;
  std::variant<std::vector<float>, std::vector<double>, std::vector<std::int32_t>,
               std::vector<std::string>, std::vector<Node*>>
      data_;
};

}  // namespace iface
