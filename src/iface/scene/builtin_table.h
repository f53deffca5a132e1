// Internal: the hook between the generated node table and node.cpp.
#pragma once

#include <vector>

#include "iface/scene/node.h"

namespace iface::detail {
void buildBuiltinNodeTypes(std::vector<NodeType>& out);  // generated
void addBuiltinField(NodeType& t, const char* name, FieldType type, Access access, FieldValue def);
}  // namespace iface::detail
