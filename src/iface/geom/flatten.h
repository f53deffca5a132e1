// Walks a (PROTO-expanded) scene and lists what is drawn: every Shape with its world matrix
// (clause 4.4.3 transformation hierarchy, clause 6.52 Transform), and every node that was skipped
// because it draws nothing or cannot be followed.
#pragma once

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

struct FlattenOptions {
  // Follow Inline nodes whose files the parser loaded (Scene::inlined).
  bool follow_inlines = true;
};

// Every drawable or environment node below the grouping nodes (Shape, lights, Viewpoint,
// Background, ...), in document order, with its world matrix and the grouping nodes from the root
// down to it. Grouping follows the rules of flattenScene.
using SceneVisitor = std::function<void(const Node& leaf, const Mat4& world, const std::vector<const Node*>& ancestors)>;
void walkScene(const Scene& scene, const FlattenOptions& opts, const SceneVisitor& visit);

// Shapes in document order. Switch shows its chosen child (whichChoice), LOD its first level,
// Collision its children (not its proxy), Billboard and Anchor their children.
std::vector<DrawItem> flattenScene(const Scene& scene, const FlattenOptions& opts = {});

// A node's Transform matrix from its fields (translation, rotation, scale, scaleOrientation, center).
Mat4 transformMatrix(const Node& transform);

}  // namespace iface
