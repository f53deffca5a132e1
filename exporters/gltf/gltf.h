// glTF 2.0 export (Khronos glTF 2.0; written with tinygltf): static VRML97 scenes, and animated
// faces — the rig's expressions as morph targets, the composited weight timeline as a weights
// animation, rigid changes as node animations. docs/gltf.md has every mapping rule.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "iface/anim/timeline.h"
#include "iface/bake/baked.h"
#include "iface/base/diagnostics.h"
#include "iface/base/resolver.h"
#include "iface/geom/flatten.h"
#include "iface/rig/rig.h"
#include "iface/scene/node.h"

namespace iface {

struct GltfOptions {
  bool binary = true;   // .glb; false: .gltf with the buffer and images embedded as data URIs
  bool draco = false;   // KHR_draco_mesh_compression on base attributes and indices
  bool meshopt = false; // EXT_meshopt_compression + KHR_mesh_quantization (also morph deltas, animation)
  // Scene conversion with meshopt joins the meshes nothing animates by material and drops the
  // nodes left empty (docs/gltf.md); keep_nodes writes the hierarchy as the VRML file has it.
  bool keep_nodes = false;
  // For rigToGltf from a timeline: the tolerances of the bake stage's keyframe reduction
  // (weights, rotations, translations as a fraction of the face's size, scales; iface/bake/baked.h).
  BakeTolerance tolerance;
  int segments = 32;  // tessellation of Sphere, Cylinder and Cone: segments around
  // Write every morph target densely (no sparse accessors, zeros stored): for viewers with
  // sparse-accessor bugs (docs/viewers.md) and for comparisons (bench/bake_bench). With
  // dense_targets_everywhere, also every expression on every moving mesh (what exporters without
  // per-mesh targets write).
  bool dense_targets = false;
  bool dense_targets_everywhere = false;
  // Where ImageTexture files come from (--root, size caps); null: a FileResolver with no root.
  std::shared_ptr<Resolver> resolver;
  // Cap on the VRML nodes exported with every USE expanded (glTF has no shared subtrees).
  // Unit: nodes.
  std::size_t max_expanded_nodes = kDefaultMaxExpandedNodes;
};

// What an export did, for the command's report and the tests.
struct GltfReport {
  std::size_t nodes = 0, meshes = 0, primitives = 0, materials = 0, textures = 0;
  std::size_t shared_meshes = 0;  // shapes that reuse an equal mesh written before
  std::size_t merged_primitives = 0;  // meshopt: static primitives joined by material (0: none)
  std::size_t morph_targets = 0, sparse_targets = 0, animations = 0, channels = 0;
  std::size_t color_targets = 0;  // morph targets carrying COLOR_0 (colour deltas, linear light)
  std::size_t dropped_deltas = 0;  // bake: point and normal deltas below what the tolerance can see
  std::size_t material_channels = 0;  // KHR_animation_pointer channels of Material colour deltas
  std::size_t frames = 0, keys_before = 0, keys_after = 0;  // weights channel keyframes
  std::size_t bytes = 0;
  std::map<std::string, std::size_t> not_carried;  // node type -> count (each also a warning)
};

// A glTF file as the exporter made it, in pieces: a .glb's header and JSON chunk, its binary
// chunk, the binary chunk's padding (a .gltf: one piece). Why pieces: joining them copies the whole
// binary buffer into a new block of the file's size (about 6 % of the CPU time and 12 MB of the
// peak of converting 4,000 shapes; docs/gltf.md, "Speed"); writeFile takes the pieces as they are.
class GltfBytes {
 public:
  GltfBytes();
  ~GltfBytes();
  GltfBytes(GltfBytes&&) noexcept;
  GltfBytes& operator=(GltfBytes&&) noexcept;
  GltfBytes(const GltfBytes&) = delete;
  GltfBytes& operator=(const GltfBytes&) = delete;

  // The pieces in file order; valid while this object lives and is not changed.
  std::vector<std::string_view> pieces() const;
  // The file's length. Unit: bytes.
  std::size_t size() const;
  // The whole file in one string.
  std::string joined() const;

  struct Parts;  // internal to the exporter
  Parts& parts() { return *parts_; }

 private:
  std::unique_ptr<Parts> parts_;
};

// A static scene (PROTO instances expanded here) to glTF bytes. Everything that cannot be
// carried (sensors, Script, Text, ...) is a warning naming the node and its position.
bool sceneToGltf(const Scene& scene, const GltfOptions& opts, std::string& out, GltfReport* report,
                 DiagnosticSink& sink);
// The same, in pieces (for writing a large file without joining it first).
bool sceneToGltf(const Scene& scene, const GltfOptions& opts, GltfBytes& out, GltfReport* report,
                 DiagnosticSink& sink);

// The rig's canonical face with, on each mesh the rig moves, one morph target per expression that
// moves that mesh (in rig order, names in mesh.extras.targetNames), animated by the timeline
// (nullptr: no animation): one weights channel per mesh.
bool rigToGltf(const FaceRig& rig, const anim::WeightTimeline* timeline, const GltfOptions& opts, std::string& out,
               GltfReport* report, DiagnosticSink& sink);

// The same from the bake stage's result (made from this rig; nullptr: no animation).
bool rigToGltf(const FaceRig& rig, const BakedAnimation* baked, const GltfOptions& opts, std::string& out,
               GltfReport* report, DiagnosticSink& sink);
// Both, in pieces (for writing a large file without joining it first).
bool rigToGltf(const FaceRig& rig, const anim::WeightTimeline* timeline, const GltfOptions& opts, GltfBytes& out,
               GltfReport* report, DiagnosticSink& sink);
bool rigToGltf(const FaceRig& rig, const BakedAnimation* baked, const GltfOptions& opts, GltfBytes& out,
               GltfReport* report, DiagnosticSink& sink);

// The face without animation (a literal nullptr picks this one, for either of the above).
inline bool rigToGltf(const FaceRig& rig, std::nullptr_t, const GltfOptions& opts, std::string& out,
                      GltfReport* report, DiagnosticSink& sink) {
  return rigToGltf(rig, static_cast<const BakedAnimation*>(nullptr), opts, out, report, sink);
}
inline bool rigToGltf(const FaceRig& rig, std::nullptr_t, const GltfOptions& opts, GltfBytes& out,
                      GltfReport* report, DiagnosticSink& sink) {
  return rigToGltf(rig, static_cast<const BakedAnimation*>(nullptr), opts, out, report, sink);
}

}  // namespace iface
