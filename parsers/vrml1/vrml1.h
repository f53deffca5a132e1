// VRML 1.0 reader ("#VRML V1.0 ascii", the VRML 1.0C specification of 1996): the 36 node types of
// the specification read into the VRML97 scene model, as vrml1tovrml2 did. The traversal state of
// VRML 1.0 (property nodes that apply to the shapes after them, Separators that save and restore
// it, transformations that accumulate) becomes VRML97 structure: each transformation opens a
// Transform holding the nodes that follow it, each shape becomes a Shape with the Appearance and
// geometry its state gives. What VRML97 cannot express is a warning at the node's position.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "iface/base/diagnostics.h"
#include "iface/scene/node.h"

namespace iface {

// True when the text (after an optional UTF-8 byte-order mark) starts with "#VRML V1.0 ascii".
bool isVrml1(std::string_view text);

struct Vrml1Options {
  // Cap on how deeply nodes may nest (each level is reader stack). Unit: levels.
  std::uint32_t max_nesting_depth = 512;
  // Cap on the number of nodes read, so that tiny hostile input cannot exhaust memory. Unit: nodes.
  std::size_t max_nodes = 5'000'000;
};

// Reads VRML 1.0 text into a VRML97 scene. Always returns a scene (possibly partial); errors and
// warnings go to the sink with `file_name:line:col` positions.
std::unique_ptr<Scene> parseVrml1(std::string_view text, const std::string& file_name, const Vrml1Options& options,
                                  DiagnosticSink& sink);

}  // namespace iface
