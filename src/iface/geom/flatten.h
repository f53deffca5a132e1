// Walks a (PROTO-expanded) scene and lists what is drawn: every Shape with its world matrix
// (clause 4.4.3 transformation hierarchy, clause 6.52 Transform), and every node that was skipped
// because it draws nothing or cannot be followed.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "iface/base/math.h"
#include "iface/scene/node.h"

namespace iface {

struct DrawItem {
  const Node* shape = nullptr;     // the Shape
  const Node* geometry = nullptr;  // its geometry (may be nullptr)
  Mat4 world;                      // local to world
  std::vector<const Node*> ancestors;  // grouping nodes from the root down to the Shape
};

// Cap on the nodes one walk visits with every USE followed (a USE is a copy when a scene is
// drawn or exported): 30 levels of DEF/USE doubling are a 1.4 KB file of 2^30 instances.
// Unit: nodes (node visits).
inline constexpr std::size_t kDefaultMaxExpandedNodes = 1'000'000;

struct FlattenOptions {
  // Follow Inline nodes whose files the parser loaded (Scene::inlined).
  bool follow_inlines = true;
  // The walk stops (walkScene returns false) after this many node visits.
  std::size_t max_expanded_nodes = kDefaultMaxExpandedNodes;
};

// Every drawable or environment node below the grouping nodes (Shape, lights, Viewpoint,
// Background, ...), in document order, with its world matrix and the grouping nodes from the root
// down to it. Grouping follows the rules of flattenScene.
using SceneVisitor = std::function<void(const Node& leaf, const Mat4& world, const std::vector<const Node*>& ancestors)>;
// Returns false when it stopped at FlattenOptions::max_expanded_nodes.
bool walkScene(const Scene& scene, const FlattenOptions& opts, const SceneVisitor& visit);

// Shapes in document order. Switch shows its chosen child (whichChoice), LOD its first level,
// Collision its children (not its proxy), Billboard and Anchor their children.
// Stops at FlattenOptions::max_expanded_nodes; `complete` (when given) says whether it did not.
std::vector<DrawItem> flattenScene(const Scene& scene, const FlattenOptions& opts = {}, bool* complete = nullptr);

// A node's Transform matrix from its fields (translation, rotation, scale, scaleOrientation, center).
Mat4 transformMatrix(const Node& transform);

}  // namespace iface
