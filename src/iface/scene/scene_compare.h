// Deep structural comparison of two scenes: what "parse -> write -> parse gives an equal scene"
// means. Compares statements in order, node types, DEF names, USE sharing (the same node in two
// places must be the same node in both scenes), fields as written (exact numbers), IS bindings,
// Script interfaces, PROTO/EXTERNPROTO declarations and ROUTEs.
#pragma once

#include <string>

#include "iface/scene/node.h"

namespace iface {

struct CompareOptions {
  bool comments = false;  // also compare kept comments
};

// True when equal; otherwise false with a description of the first difference in *why.
bool scenesEqual(const Scene& a, const Scene& b, std::string* why = nullptr, CompareOptions opts = {});

}  // namespace iface
