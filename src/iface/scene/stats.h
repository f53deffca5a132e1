// Counts over a scene, for `iface info`: a file and its canonical rewrite give the same counts.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "iface/scene/node.h"

namespace iface {

struct SceneStats {
  std::map<std::string, std::uint64_t> nodes_by_type;  // every distinct node, PROTO bodies included
  std::uint64_t nodes = 0;
  std::uint64_t def = 0;          // nodes with a DEF name
  std::uint64_t use = 0;          // USE references
  std::uint64_t proto = 0;        // PROTO declarations (nested ones included)
  std::uint64_t externproto = 0;  // EXTERNPROTO declarations
  std::uint64_t route = 0;
  std::uint64_t script = 0;       // Script nodes
  std::uint64_t coordinate_points = 0;  // points of all Coordinate nodes
  std::uint64_t faces = 0;              // polygons of all IndexedFaceSet nodes
};

SceneStats computeStats(const Scene& scene);

// The stats as a JSON object (keys in a fixed order).
std::string statsToJson(const SceneStats& s);

}  // namespace iface
