// glTF 2.0 export (Khronos glTF 2.0; written with tinygltf): static VRML97 scenes, and animated
// faces — the rig's expressions as morph targets, the composited weight timeline as a weights
// animation, rigid changes as node animations. docs/gltf.md has every mapping rule.
#pragma once

#include <cstddef>
#include <map>
#include <string>

#include "iface/anim/timeline.h"
#include "iface/base/diagnostics.h"
#include "iface/geom/flatten.h"
#include "iface/rig/rig.h"
#include "iface/scene/node.h"

namespace iface {

struct GltfOptions {
  bool binary = true;   // .glb; false: .gltf with the buffer and images embedded as data URIs
  bool draco = false;   // KHR_draco_mesh_compression on base attributes and indices
  bool meshopt = false; // EXT_meshopt_compression + KHR_mesh_quantization (also morph deltas, animation)
  // Keyframe reduction: a key is dropped when the linear curve without it stays within this of
  // every sampled frame. Units: weight (morph weights); radians (rotations); fraction of the
  // face's bounding-box diagonal (translations); ratio (scales).
  double weight_tolerance = 0.001;
  double rotation_tolerance = 0.0005;
  double translation_tolerance = 1e-5;
  double scale_tolerance = 1e-5;
  int segments = 32;  // tessellation of Sphere, Cylinder and Cone: segments around
  // Write every morph target densely (no sparse accessors, zeros stored): what other exporters
  // write; for comparisons (bench/bake_bench).
  bool dense_targets = false;
  // Cap on the VRML nodes exported with every USE expanded (glTF has no shared subtrees).
  // Unit: nodes.
  std::size_t max_expanded_nodes = kDefaultMaxExpandedNodes;
};

// What an export did, for the command's report and the tests.
struct GltfReport {
  std::size_t nodes = 0, meshes = 0, primitives = 0, materials = 0, textures = 0;
  std::size_t morph_targets = 0, sparse_targets = 0, animations = 0, channels = 0;
  std::size_t frames = 0, keys_before = 0, keys_after = 0;  // weights channel keyframes
  std::size_t bytes = 0;
  std::map<std::string, std::size_t> not_carried;  // node type -> count (each also a warning)
};

// A static scene (PROTO instances expanded here) to glTF bytes. Everything that cannot be
// carried (sensors, Script, Text, ...) is a warning naming the node and its position.
bool sceneToGltf(const Scene& scene, const GltfOptions& opts, std::string& out, GltfReport* report,
                 DiagnosticSink& sink);

// The rig's canonical face with one morph target per expression (in rig order, names in
// mesh.extras.targetNames), animated by the timeline (nullptr: no animation).
bool rigToGltf(const FaceRig& rig, const anim::WeightTimeline* timeline, const GltfOptions& opts, std::string& out,
               GltfReport* report, DiagnosticSink& sink);

}  // namespace iface
