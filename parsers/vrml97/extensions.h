// Node types and fields that other browsers added to VRML97, by the set they belong to, so that a
// lenient read can say whose extension it skipped ("KbdSensor (a Cortona extension)").
#pragma once

#include <string>
#include <string_view>

namespace iface {

// "a Cortona extension", "a Castle Game Engine extension", "an X3D node", ... for a known
// extension node type; "" otherwise.
std::string extensionSetOfNode(std::string_view type_name);

// The set for a known extension field of a standard node type ("a Castle Game Engine extension"
// for Appearance.normalTexture, "an X3D field" for Switch.children); "" otherwise.
std::string extensionSetOfField(std::string_view type_name, std::string_view field_name);

}  // namespace iface
