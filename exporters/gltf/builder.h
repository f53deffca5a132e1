// Internal to exporters/gltf: the glTF model under construction (tinygltf types stay in this
// directory's .cpp files and this private header).
#pragma once

#include <algorithm>
#include <tiny_gltf.h>

#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "exporters/gltf/byte_buffer.h"
#include "exporters/gltf/gltf.h"
#include "iface/bake/reduce.h"
#include "iface/geom/mesh.h"

namespace iface {

struct GltfBytes::Parts {
  std::string head;             // a .glb: header, JSON chunk, the binary chunk's header; a .gltf: all
  gltf_detail::ByteBuffer bin;  // the binary chunk's data
  std::size_t pad = 0;          // zero bytes after it (chunks are 4-byte aligned). Unit: bytes.
};

}  // namespace iface

namespace iface::gltf_detail {

// One exported Shape: what the rig needs to add morph targets to it.
struct ShapeRecord {
  const Node* shape = nullptr;
  const Node* geometry = nullptr;  // the IndexedFaceSet (or other geometry)
  const Node* coord = nullptr;     // its Coordinate (IndexedFaceSet, IndexedLineSet, PointSet)
  // IndexedLineSet and PointSet: the primitive's vertices are the Coordinate's points in order
  // (tri is empty), so a morph target is the point deltas themselves.
  bool points_are_vertices = false;
  int mesh = -1;
  std::vector<int> nodes;          // glTF nodes instancing the mesh
  TriMesh tri;                     // as exported (the vertex split map is tri.source_coord)
};

// The glTF nodes that stand for one VRML Transform (1, or 3 when center/scaleOrientation need
// the extra nodes of docs/gltf.md), and how to set them from a TRS.
struct TransformRecord {
  const Node* vrml = nullptr;
  int outer = -1;   // translation (T + C ...) and rotation
  int middle = -1;  // scale (and scaleOrientation) when split, else -1
  int inner = -1;   // the un-centering node when split, else -1
  Vec3 center;
  Quat scale_orientation;
  bool split = false;
};

// One animated field: TimeSensor -> interpolator -> target.field, with the ROUTEs that make it.
struct AnimTrack {
  const Node* sensor = nullptr;
  // A ScalarInterpolator between the sensor and the interpolator (sensor fraction -> pace ->
  // interp's set_fraction, clause 4.10.3's cascade: a baked mesh's pace), or nullptr.
  const Node* pace = nullptr;
  const Node* interp = nullptr;
  const Node* target = nullptr;
  std::string field;
  std::vector<const Route*> routes;
};

class Builder {
 public:
  Builder(const GltfOptions& o, DiagnosticSink& s, GltfReport* r) : opts(o), sink(s), report(r) {}

  // ---- buffers and accessors
  int addView(const void* data, std::size_t bytes, int target = 0, std::size_t stride = 0);
  // A view of bytes already in place (buffer 0: bin), without writing any.
  int addViewRecord(int buffer, std::size_t offset, std::size_t bytes, int target, std::size_t stride);
  int addAccessor(int view, int component_type, std::size_t count, int type, std::vector<double> min = {},
                  std::vector<double> max = {}, bool normalized = false);
  int vec3Accessor(const std::vector<Vec3>& v, int target, bool with_bounds);
  int floatAccessor(const std::vector<float>& v, int type, bool with_bounds);
  int indexAccessor(const std::vector<std::uint32_t>& idx, std::size_t vertex_count);

  // ---- the scene
  void exportScene(const Scene& expanded);
  void warnNotCarried(const Node* n, const std::string& why);

  // VRML animation (interp_export.cpp): what the ROUTEs animate (before exportScene), and the
  // glTF animations for it (after).
  void analyseAnimation(const Scene& expanded);
  void exportAnimation();
  std::vector<AnimTrack> tracks;
  std::set<const Node*> animated_nodes;     // TimeSensors and interpolators that are converted
  std::set<const Node*> event_started;      // TimeSensors started by events (not from load)
  std::set<const Route*> converted_routes;
  std::map<const Node*, int> material_of_vrml;  // Material node -> glTF material

  // Inline nodes whose files were read (--inline): by the Inline's position (the expanded view
  // copies nodes, so pointers do not survive), the scene to export in its place.
  std::map<std::tuple<FileId, std::uint32_t, std::uint32_t>, const Scene*> inline_scenes;

  // Writes the model (binary or embedded .gltf).
  bool finish(GltfBytes& out);

  const GltfOptions& opts;
  DiagnosticSink& sink;
  GltfReport* report;
  tinygltf::Model model;
  ByteBuffer bin;  // the BIN chunk: every view's bytes
  std::vector<ShapeRecord> shapes;
  std::map<const Node*, TransformRecord> transforms;
  std::map<const Node*, int> mesh_of_shape;
  std::map<int, std::size_t> shape_of_mesh;  // glTF mesh -> index in shapes
  std::size_t expanded_nodes = 0;            // VRML nodes exported so far, USEs counted each time
  std::map<std::pair<const Node*, bool>, int> material_of_appearance;  // (Appearance, double-sided)
  std::map<std::tuple<const Node*, bool, bool>, int> material_of_plain;  // untextured: (Material, colours, double-sided)
  std::map<std::string, std::vector<int>> material_of_value;          // a key of the factors -> materials
  std::map<std::uint64_t, std::vector<int>> mesh_of_geometry;         // meshKey -> glTF meshes
  std::map<std::string, int> texture_of_url;
  std::string base_dir;  // for texture urls
  bool keep_corner_map = false;  // rig exports need TriMesh::corner_vertex
  bool share_meshes = false;     // equal meshes and materials become one (scene conversion; not rig exports)
  std::size_t fallback_bytes = 0;  // meshopt: the size of the uncompressed fallback buffer
  // meshopt: the EXT_meshopt_compression object of each re-encoded view (tinygltf's BufferView
  // has no extensions member; writeModelJson writes them).
  struct MeshoptView {
    int view;
    std::size_t byte_offset, byte_length, byte_stride, count;
    std::string mode, filter;
  };
  std::vector<MeshoptView> meshopt_views;

  // Lists an extension in extensionsUsed (and extensionsRequired when `required`), once.
  void useExtension(const std::string& name, bool required = false);

 private:
  int exportNode(const Node* n, int depth);
  void exportChildren(const FieldValue& children, std::vector<int>& out, int depth);
  int exportTransform(const Node* n, int depth);
  int exportShape(const Node* shape);
  int exportMaterial(const Node* appearance, bool has_colors, bool double_sided, bool& unlit_out);
  int exportTexture(const Node* texture);
  bool addTriangles(tinygltf::Primitive& prim, const TriMesh& m, bool textured);
  bool writtenAs(int mesh, const TriMesh& m, bool textured);
  bool addLines(tinygltf::Primitive& prim, const Node& geometry);
  bool addPoints(tinygltf::Primitive& prim, const Node& geometry);
  int exportLight(const Node* n);
  int exportViewpoint(const Node* n);
};

// VRML97 colours are sRGB-encoded (browsers put them on screen as they are); glTF's colour
// factors, COLOR_0 and light colours are linear (glTF 2.0 section 3.9.2). The sRGB transfer
// function's inverse (IEC 61966-2-1): c / 12.92 up to 0.04045, else ((c + 0.055) / 1.055)^2.4.
// Unit: colour component in [0, 1] both ways. Defined in scene_export.cpp.
float srgbToLinear(float c);
Vec3 srgbToLinear(const Vec3& c);
// Every ROUTE of a scene: the file's statements and those written inside node bodies (Annex A
// nodeBodyElement; the 3ds max exporter puts them in its root Transform), in document order.
std::vector<const Route*> sceneRoutes(const Scene& s);

// Adds a LINEAR sampler and a channel to it driving `path` of `node` (-1: none, for pointer
// channels); returns the channel's index. Defined in rig_export.cpp.
int addLinearChannel(tinygltf::Animation& anim, int input, int output, int node, const char* path);

// Compresses the primitive's base attributes and indices with Draco (KHR_draco_mesh_compression),
// keeping vertex order (sequential encoding; checked by decoding). Defined in draco.cpp.
bool dracoCompress(Builder& b, tinygltf::Primitive& prim, const TriMesh& m, DiagnosticSink& sink);

// Reading and rewriting the model's own accessors in the binary buffer (the meshopt and merge
// passes). Defined in meshopt.cpp.
// Bytes of one element (component size times components).
std::size_t elementBytes(const tinygltf::Accessor& a);
// The accessor's first byte in Builder::bin (its view's offset plus its own).
unsigned char* accessorBytes(Builder& b, const tinygltf::Accessor& a);
// An index accessor (unsigned byte, short or int components) as 32-bit indices, and back.
std::vector<std::uint32_t> readIndices(Builder& b, const tinygltf::Accessor& a);
void writeIndices(Builder& b, const tinygltf::Accessor& a, const std::vector<std::uint32_t>& idx);

// Sets an accessor's per-component bounds from `values` numbers, comps per element, value(i)
// giving number i (glTF requires exact bounds on POSITION).
template <class Value>
void setBounds(tinygltf::Accessor& a, std::size_t comps, std::size_t values, Value value) {
  a.minValues.assign(comps, 1e300);
  a.maxValues.assign(comps, -1e300);
  for (std::size_t i = 0; i < values; ++i) {
    const double v = value(i);
    a.minValues[i % comps] = std::min(a.minValues[i % comps], v);
    a.maxValues[i % comps] = std::max(a.maxValues[i % comps], v);
  }
}

// The model's glTF JSON, compact, with buffer 0 standing for the BIN chunk of `bin_bytes` bytes
// (its URI `data_uri` when not empty: a .gltf) and the meshopt views' extensions. Defined in json_out.cpp.
std::string writeModelJson(const Builder& b, std::size_t bin_bytes, const std::string& data_uri);

// Re-encodes the finished model's buffer views with meshoptimizer (EXT_meshopt_compression) and
// quantizes attributes (KHR_mesh_quantization). Defined in meshopt.cpp.
bool meshoptCompress(Builder& b, DiagnosticSink& sink);

// Joins the primitives of the meshes nothing animates, in world space, one per (material, mode,
// attribute layout), and prunes the hierarchy left empty (scene conversion with --meshopt).
// Returns the primitives joined (0: nothing changed). Defined in merge.cpp.
std::size_t mergeStaticMeshes(Builder& b);
// Drops nodes, meshes, accessors and views nothing refers to, with their bytes; the views of buffer 1
// (in `second`, which mergeStaticMeshes writes) are packed after the others. In merge.cpp.
void compactModel(Builder& b, const ByteBuffer* second = nullptr);

}  // namespace iface::gltf_detail
