// Static meshes merged by material for `--meshopt` scene conversion (docs/gltf.md, "Compression").
// A many-shape file (a KiCad part: thousands of small shapes, a few materials) is mostly JSON once
// its geometry is quantized: each shape costs a node, a mesh and three accessors and views (about
// 650 bytes) for a few vertices. Shapes that nothing animates are put into world space and joined,
// one primitive per (material, mode, attribute layout), as gltfpack does by default; the hierarchy
// left empty is pruned. `keep_nodes` keeps the hierarchy as written.
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

#include "exporters/gltf/builder.h"

namespace iface::gltf_detail {

namespace {

// A mesh used by several nodes is copied into each place only when small: a large one stays
// instanced (its vertices once, a node per use), which is smaller than its copies. Unit: vertices.
constexpr std::size_t kMergeInstancedVertices = 256;

using Mat4 = std::array<double, 16>;  // column-major, as glTF's node.matrix

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[static_cast<std::size_t>(k * 4 + row)] * b[static_cast<std::size_t>(c * 4 + k)];
      r[static_cast<std::size_t>(c * 4 + row)] = s;
    }
  return r;
}

// glTF 2.0 section 3.5.3: matrix, or T * R * S.
Mat4 localMatrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    Mat4 m{};
    for (std::size_t i = 0; i < 16; ++i) m[i] = n.matrix[i];
    return m;
  }
  double t[3] = {0, 0, 0}, s[3] = {1, 1, 1}, q[4] = {0, 0, 0, 1};
  for (std::size_t i = 0; i < 3 && i < n.translation.size(); ++i) t[i] = n.translation[i];
  for (std::size_t i = 0; i < 3 && i < n.scale.size(); ++i) s[i] = n.scale[i];
  for (std::size_t i = 0; i < 4 && i < n.rotation.size(); ++i) q[i] = n.rotation[i];
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  Mat4 m{};
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[static_cast<std::size_t>(c * 4 + row)] = r[c * 3 + row] * s[c];
  m[12] = t[0], m[13] = t[1], m[14] = t[2], m[15] = 1;
  return m;
}

// The inverse transpose of the upper 3x3 (for normals), row-major, up to a positive factor, and
// the determinant (its sign says whether the transform mirrors).
std::array<double, 9> normalMatrix(const Mat4& m, double& det) {
  const double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6], i = m[10];
  det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  // The cofactor matrix is det times the inverse transpose: its sign follows det's.
  const double s = det < 0 ? -1 : 1;
  return {s * (e * i - f * h), -s * (d * i - f * g), s * (d * h - e * g),
          -s * (b * i - c * h), s * (a * i - c * g), -s * (a * h - b * g),
          s * (b * f - c * e), -s * (a * f - c * d), s * (a * e - b * d)};
}

struct Piece {
  int prim_mesh, prim;  // the primitive
  Mat4 world;
};

// The nodes an animation channel drives (any path).
std::vector<bool> animatedNodes(const tinygltf::Model& model) {
  std::vector<bool> animated(model.nodes.size(), false);
  for (const auto& anim : model.animations)
    for (const auto& ch : anim.channels)
      if (ch.target_node >= 0 && static_cast<std::size_t>(ch.target_node) < animated.size())
        animated[static_cast<std::size_t>(ch.target_node)] = true;
  return animated;
}

// A primitive this pass can join: plain accessors (a view of its own layout, no sparse data),
// no morph targets, no extension, a mode whose elements survive concatenation.
bool joinable(const Builder& b, const tinygltf::Primitive& p) {
  if (!p.targets.empty() || !p.extensions.empty()) return false;
  if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != TINYGLTF_MODE_LINE && p.mode != TINYGLTF_MODE_POINTS) return false;
  if (p.attributes.find("POSITION") == p.attributes.end()) return false;
  auto plain = [&](int ai) {
    const tinygltf::Accessor& a = b.model.accessors[static_cast<std::size_t>(ai)];
    if (a.bufferView < 0 || a.sparse.isSparse) return false;
    const auto& v = b.model.bufferViews[static_cast<std::size_t>(a.bufferView)];
    return v.byteStride == 0 || v.byteStride == elementBytes(a);
  };
  for (const auto& [name, a] : p.attributes) {
    if (name != "POSITION" && name != "NORMAL" && name != "TEXCOORD_0" && name != "COLOR_0") return false;
    if (!plain(a)) return false;
    const tinygltf::Accessor& acc = b.model.accessors[static_cast<std::size_t>(a)];
    if (name != "COLOR_0" && acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) return false;
  }
  return p.indices < 0 || plain(p.indices);
}

}  // namespace

std::size_t mergeStaticMeshes(Builder& b) {
  auto& model = b.model;
  if (model.scenes.size() != 1) return 0;
  for (const auto& anim : model.animations)
    for (const auto& ch : anim.channels)
      if (ch.target_path == "pointer") {
        // Pointers to nodes or meshes would name indices this pass changes.
        auto e = ch.target_extensions.find("KHR_animation_pointer");
        if (e == ch.target_extensions.end()) return 0;
        const std::string ptr = e->second.Get("pointer").Get<std::string>();
        if (ptr.rfind("/materials/", 0) != 0) return 0;
      }
  const std::size_t nodes = model.nodes.size();
  const std::vector<bool> animated = animatedNodes(model);
  std::vector<int> uses(model.meshes.size(), 0);
  for (const auto& n : model.nodes)
    if (n.mesh >= 0) ++uses[static_cast<std::size_t>(n.mesh)];

  // The scene's static nodes with their world matrices.
  struct Group {
    std::vector<Piece> pieces;
    std::size_t vertices = 0;
    std::size_t indices = 0;  // of the joined primitive (a piece without indices: one per vertex)
  };
  std::map<std::tuple<int, int, std::string>, Group> groups;  // (material, mode, layout)
  std::vector<bool> emptied(nodes, false);
  std::vector<bool> seen(nodes, false);
  std::vector<std::pair<int, Mat4>> stack;
  for (int r : model.scenes[0].nodes) stack.push_back({r, identity()});
  while (!stack.empty()) {
    auto [ni, parent] = stack.back();
    stack.pop_back();
    if (ni < 0 || static_cast<std::size_t>(ni) >= nodes || seen[static_cast<std::size_t>(ni)]) continue;
    seen[static_cast<std::size_t>(ni)] = true;
    const tinygltf::Node& n = model.nodes[static_cast<std::size_t>(ni)];
    if (animated[static_cast<std::size_t>(ni)]) continue;  // it and everything under it moves
    Mat4 world = mul(parent, localMatrix(n));
    for (int c : n.children) stack.push_back({c, world});
    if (n.mesh < 0 || !n.weights.empty()) continue;
    const tinygltf::Mesh& mesh = model.meshes[static_cast<std::size_t>(n.mesh)];
    if (!mesh.weights.empty()) continue;
    bool ok = true;
    std::size_t mesh_vertices = 0;
    for (const auto& p : mesh.primitives) {
      ok = ok && joinable(b, p);
      if (ok) mesh_vertices += model.accessors[static_cast<std::size_t>(p.attributes.at("POSITION"))].count;
    }
    if (!ok || (uses[static_cast<std::size_t>(n.mesh)] > 1 && mesh_vertices > kMergeInstancedVertices)) continue;
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const auto& p = mesh.primitives[pi];
      std::string layout;
      for (const auto& [name, a] : p.attributes) {
        const tinygltf::Accessor& acc = model.accessors[static_cast<std::size_t>(a)];
        layout += name + ":" + std::to_string(acc.componentType) + ":" + std::to_string(acc.type) + ":" +
                  std::to_string(acc.normalized) + ";";
      }
      Group& g = groups[{p.material, p.mode, layout}];
      g.pieces.push_back({n.mesh, static_cast<int>(pi), world});
      const std::size_t count = model.accessors[static_cast<std::size_t>(p.attributes.at("POSITION"))].count;
      g.vertices += count;
      g.indices += p.indices >= 0 ? model.accessors[static_cast<std::size_t>(p.indices)].count : count;
    }
    emptied[static_cast<std::size_t>(ni)] = true;
  }
  std::size_t joined = 0;
  for (const auto& [key, g] : groups) joined += g.pieces.size();
  if (joined < 2) return 0;

  // The joined primitives, one mesh in world space under a node at the scene's root, written
  // into a buffer of their own (views of buffer 1 until compactModel packs them after the views
  // kept): room for every group's streams and indices is reserved at once and each piece is
  // copied to its place. Why not at the end of the buffer: it holds the pieces, and growing it by
  // their size copied the whole buffer into fresh memory (a tenth of converting 4,000 shapes);
  // packed, the joined bytes land on pages the pieces had.
  auto primitiveOf = [&](const Piece& piece) -> const tinygltf::Primitive& {
    return model.meshes[static_cast<std::size_t>(piece.prim_mesh)].primitives[static_cast<std::size_t>(piece.prim)];
  };
  auto countOf = [&](const tinygltf::Primitive& p) {
    return model.accessors[static_cast<std::size_t>(p.attributes.at("POSITION"))].count;
  };
  std::size_t added = 0;
  for (const auto& [key, g] : groups) {
    const tinygltf::Primitive& first = primitiveOf(g.pieces[0]);
    for (const auto& [name, ai] : first.attributes) added += g.vertices * elementBytes(model.accessors[static_cast<std::size_t>(ai)]) + 4;
    added += g.indices * (g.vertices > 65535 ? 4 : 2) + 4;
  }
  ByteBuffer joined_bin;
  joined_bin.reserve(added);
  // A view of `bytes` bytes at the joined buffer's end (4-byte aligned), to be filled in.
  auto newView = [&](std::size_t bytes, int target, std::size_t stride) {
    joined_bin.resize((joined_bin.size() + 3) / 4 * 4);
    const int view = b.addViewRecord(1, joined_bin.size(), bytes, target, stride);
    joined_bin.resizeForOverwrite(joined_bin.size() + bytes);  // every byte is written below
    return view;
  };
  tinygltf::Mesh merged;
  merged.name = "merged";
  for (const auto& [key, g] : groups) {
    const tinygltf::Primitive& first = primitiveOf(g.pieces[0]);
    tinygltf::Primitive out;
    out.material = first.material;
    out.mode = first.mode;
    // One view per attribute, in the order of the first piece's attributes (all pieces of a group
    // have the same layout).
    std::map<std::string, std::size_t> at;  // attribute -> next byte in its view
    for (const auto& [name, ai] : first.attributes) {
      const tinygltf::Accessor& like = model.accessors[static_cast<std::size_t>(ai)];
      const std::size_t size = elementBytes(like);
      int view = newView(g.vertices * size, TINYGLTF_TARGET_ARRAY_BUFFER, size);
      at[name] = b.model.bufferViews[static_cast<std::size_t>(view)].byteOffset;
      out.attributes[name] = b.addAccessor(view, like.componentType, g.vertices, like.type, {}, {}, like.normalized);
    }
    const bool wide = g.vertices > 65535;
    const int iview = newView(g.indices * (wide ? 4 : 2), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0);
    std::size_t index_at = b.model.bufferViews[static_cast<std::size_t>(iview)].byteOffset;
    std::size_t base = 0;
    for (const Piece& piece : g.pieces) {
      const tinygltf::Primitive& p = primitiveOf(piece);
      const std::size_t count = countOf(p);
      double det = 1;
      const std::array<double, 9> nm = normalMatrix(piece.world, det);
      for (const auto& [name, ai] : p.attributes) {
        const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(ai)];
        const std::size_t size = elementBytes(a);
        unsigned char* s = joined_bin.data() + at[name];
        at[name] += count * size;
        std::memcpy(s, accessorBytes(b, a), count * size);
        if (name != "POSITION" && name != "NORMAL") continue;
        for (std::size_t v = 0; v < count; ++v) {
          float x[3];
          std::memcpy(x, s + v * 12, 12);
          double y[3];
          for (int row = 0; row < 3; ++row) {
            const std::size_t r = static_cast<std::size_t>(row);
            y[row] = name == "POSITION"
                         ? piece.world[r] * x[0] + piece.world[4 + r] * x[1] + piece.world[8 + r] * x[2] + piece.world[12 + r]
                         : nm[3 * r] * x[0] + nm[3 * r + 1] * x[1] + nm[3 * r + 2] * x[2];
          }
          if (name == "NORMAL") {
            double len = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
            if (len > 0)
              for (double& c : y) c /= len;
          }
          for (int k = 0; k < 3; ++k) x[k] = static_cast<float>(y[k]);
          std::memcpy(s + v * 12, x, 12);
        }
      }
      // Indices, offset; a mirroring transform reverses each triangle so that it keeps facing out.
      std::vector<std::uint32_t> own;
      if (p.indices >= 0) {
        own = readIndices(b, model.accessors[static_cast<std::size_t>(p.indices)]);
      } else {
        own.resize(count);
        for (std::size_t i = 0; i < count; ++i) own[i] = static_cast<std::uint32_t>(i);
      }
      if (det < 0 && p.mode == TINYGLTF_MODE_TRIANGLES)
        for (std::size_t i = 0; i + 2 < own.size(); i += 3) std::swap(own[i + 1], own[i + 2]);
      for (std::uint32_t i : own) {
        const auto v = static_cast<std::uint32_t>(base) + i;
        if (wide) {
          std::memcpy(joined_bin.data() + index_at, &v, 4);
          index_at += 4;
        } else {
          const auto v16 = static_cast<std::uint16_t>(v);
          std::memcpy(joined_bin.data() + index_at, &v16, 2);
          index_at += 2;
        }
      }
      base += count;
    }
    // glTF requires POSITION's bounds.
    if (auto pos = out.attributes.find("POSITION"); pos != out.attributes.end()) {
      tinygltf::Accessor& pa = b.model.accessors[static_cast<std::size_t>(pos->second)];
      const unsigned char* bytes =
          joined_bin.data() + b.model.bufferViews[static_cast<std::size_t>(pa.bufferView)].byteOffset + pa.byteOffset;
      setBounds(pa, 3, base * 3, [bytes](std::size_t i) {
        float v;
        std::memcpy(&v, bytes + 4 * i, 4);
        return static_cast<double>(v);
      });
    }
    out.indices = b.addAccessor(iview, wide ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                g.indices, TINYGLTF_TYPE_SCALAR, {}, {}, false);
    merged.primitives.push_back(std::move(out));
  }
  model.meshes.push_back(std::move(merged));
  tinygltf::Node holder;
  holder.name = "merged";
  holder.mesh = static_cast<int>(model.meshes.size() - 1);
  model.nodes.push_back(holder);
  model.scenes[0].nodes.push_back(static_cast<int>(model.nodes.size() - 1));
  for (std::size_t ni = 0; ni < nodes; ++ni)
    if (emptied[ni]) model.nodes[ni].mesh = -1;
  compactModel(b, &joined_bin);
  return joined;
}

// Drops what nothing refers to any more: nodes without content (no mesh, camera, extension or
// extras, not animated, nothing kept under them), then meshes, accessors and buffer views, with
// their bytes.
void compactModel(Builder& b, const ByteBuffer* second) {
  auto& model = b.model;
  const std::size_t nodes = model.nodes.size();
  const std::vector<bool> animated = animatedNodes(model);
  // Keep a node when it holds something or a kept node is under it (children listed before use:
  // a post-order walk from each root).
  std::vector<int> keep(nodes, -1);  // -1 unknown, 0 drop, 1 keep
  std::vector<std::pair<int, bool>> stack;
  for (int r : model.scenes.empty() ? std::vector<int>{} : model.scenes[0].nodes) stack.push_back({r, false});
  while (!stack.empty()) {
    auto [ni, expanded] = stack.back();
    stack.pop_back();
    if (ni < 0 || static_cast<std::size_t>(ni) >= nodes) continue;
    auto u = static_cast<std::size_t>(ni);
    const tinygltf::Node& n = model.nodes[u];
    if (!expanded) {
      if (keep[u] != -1) continue;
      keep[u] = 0;
      stack.push_back({ni, true});
      for (int c : n.children) stack.push_back({c, false});
      continue;
    }
    bool own = n.mesh >= 0 || n.camera >= 0 || n.skin >= 0 || !n.extensions.empty() || n.extras.IsObject() ||
               animated[u];
    bool below = false;
    for (int c : n.children) below = below || (c >= 0 && static_cast<std::size_t>(c) < nodes && keep[static_cast<std::size_t>(c)] == 1);
    keep[u] = own || below ? 1 : 0;
  }
  // Nodes outside the scene (none are written so) are kept as they are.
  for (std::size_t i = 0; i < nodes; ++i)
    if (keep[i] == -1) keep[i] = 1;
  std::vector<int> node_map(nodes, -1);
  std::vector<tinygltf::Node> kept_nodes;
  for (std::size_t i = 0; i < nodes; ++i)
    if (keep[i] == 1) {
      node_map[i] = static_cast<int>(kept_nodes.size());
      kept_nodes.push_back(std::move(model.nodes[i]));
    }
  for (auto& n : kept_nodes) {
    std::vector<int> children;
    for (int c : n.children)
      if (c >= 0 && static_cast<std::size_t>(c) < nodes && node_map[static_cast<std::size_t>(c)] >= 0)
        children.push_back(node_map[static_cast<std::size_t>(c)]);
    n.children = std::move(children);
  }
  model.nodes = std::move(kept_nodes);
  for (auto& s : model.scenes) {
    std::vector<int> roots;
    for (int r : s.nodes)
      if (r >= 0 && static_cast<std::size_t>(r) < nodes && node_map[static_cast<std::size_t>(r)] >= 0)
        roots.push_back(node_map[static_cast<std::size_t>(r)]);
    s.nodes = std::move(roots);
  }
  for (auto& anim : model.animations)
    for (auto& ch : anim.channels)
      if (ch.target_node >= 0) ch.target_node = node_map[static_cast<std::size_t>(ch.target_node)];

  // Meshes the kept nodes use.
  std::vector<int> mesh_map(model.meshes.size(), -1);
  std::vector<tinygltf::Mesh> meshes;
  for (auto& n : model.nodes)
    if (n.mesh >= 0) {
      auto m = static_cast<std::size_t>(n.mesh);
      if (mesh_map[m] < 0) {
        mesh_map[m] = static_cast<int>(meshes.size());
        meshes.push_back(std::move(model.meshes[m]));
      }
      n.mesh = mesh_map[m];
    }
  model.meshes = std::move(meshes);

  // Accessors those meshes and the animations use.
  std::vector<int> acc_map(model.accessors.size(), -1);
  std::vector<tinygltf::Accessor> accessors;
  auto useAccessor = [&](int& a) {
    if (a < 0) return;
    auto u = static_cast<std::size_t>(a);
    if (acc_map[u] < 0) {
      acc_map[u] = static_cast<int>(accessors.size());
      accessors.push_back(model.accessors[u]);
    }
    a = acc_map[u];
  };
  for (auto& m : model.meshes)
    for (auto& p : m.primitives) {
      useAccessor(p.indices);
      for (auto& [name, a] : p.attributes) useAccessor(a);
      for (auto& t : p.targets)
        for (auto& [name, a] : t) useAccessor(a);
    }
  for (auto& anim : model.animations)
    for (auto& s : anim.samplers) {
      useAccessor(s.input);
      useAccessor(s.output);
    }
  model.accessors = std::move(accessors);

  // Views those accessors and the images use, packed in the buffer in place, in the order of
  // their bytes: each moves down, never up, so no view's bytes are overwritten before they move
  // (views never overlap: each was appended). No copy of the buffer: this runs on the largest
  // files. The views of `second` (buffer 1) follow, copied in.
  std::vector<bool> used(model.bufferViews.size(), false);
  auto mark = [&](int v) {
    if (v >= 0 && static_cast<std::size_t>(v) < used.size()) used[static_cast<std::size_t>(v)] = true;
  };
  for (const auto& a : model.accessors) {
    mark(a.bufferView);
    if (a.sparse.isSparse) {
      mark(a.sparse.indices.bufferView);
      mark(a.sparse.values.bufferView);
    }
  }
  for (const auto& img : model.images) mark(img.bufferView);
  std::vector<int> order;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) order.push_back(static_cast<int>(v));
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
    const tinygltf::BufferView& vx = model.bufferViews[static_cast<std::size_t>(x)];
    const tinygltf::BufferView& vy = model.bufferViews[static_cast<std::size_t>(y)];
    return std::make_pair(vx.buffer, vx.byteOffset) < std::make_pair(vy.buffer, vy.byteOffset);
  });
  std::vector<int> view_map(model.bufferViews.size(), -1);
  std::vector<tinygltf::BufferView> views;
  views.reserve(order.size());
  std::size_t at = 0;
  for (int v : order) {
    tinygltf::BufferView nv = std::move(model.bufferViews[static_cast<std::size_t>(v)]);
    // 4-byte aligned (glTF 2.0 section 3.6.2.4), as every view's old offset is (addView).
    const std::size_t aligned = (at + 3) / 4 * 4;
    if (nv.buffer == 1 && second) {
      // From the second buffer, after every view of the first: the buffer grows only where the
      // joined bytes are more than the bytes dropped.
      if (aligned + nv.byteLength > b.bin.size()) b.bin.resize(aligned + nv.byteLength);
      while (at < aligned) b.bin[at++] = 0;
      if (nv.byteLength) std::memcpy(b.bin.data() + at, second->data() + nv.byteOffset, nv.byteLength);
      nv.buffer = 0;
    } else {
      const std::size_t to = std::min(aligned, static_cast<std::size_t>(nv.byteOffset));
      while (at < to) b.bin[at++] = 0;
      if (nv.byteLength) std::memmove(b.bin.data() + at, b.bin.data() + nv.byteOffset, nv.byteLength);
    }
    nv.byteOffset = at;
    at += nv.byteLength;
    view_map[static_cast<std::size_t>(v)] = static_cast<int>(views.size());
    views.push_back(std::move(nv));
  }
  b.bin.resize(at);
  auto remap = [&](int& v) {
    if (v >= 0 && static_cast<std::size_t>(v) < view_map.size()) v = view_map[static_cast<std::size_t>(v)];
  };
  for (auto& a : model.accessors) {
    remap(a.bufferView);
    if (a.sparse.isSparse) {
      remap(a.sparse.indices.bufferView);
      remap(a.sparse.values.bufferView);
    }
  }
  for (auto& img : model.images) remap(img.bufferView);
  model.bufferViews = std::move(views);
}

}  // namespace iface::gltf_detail
