// EXT_meshopt_compression with KHR_mesh_quantization (meshoptimizer): every vertex stream,
// index buffer, morph delta and animation track is re-encoded; normals, texture coordinates and
// colours are quantized, floats that may be lossy use the exponential filter, rotations the
// quaternion filter. docs/gltf.md lists the bits.
#include <meshoptimizer.h>

#include <cmath>
#include <cstring>

#include "exporters/gltf/builder.h"

namespace iface::gltf_detail {

std::size_t elementBytes(const tinygltf::Accessor& a) {
  return static_cast<std::size_t>(tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType)) *
                                  tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type)));
}

unsigned char* accessorBytes(Builder& b, const tinygltf::Accessor& a) {
  return b.bin.data() + b.model.bufferViews[static_cast<std::size_t>(a.bufferView)].byteOffset + a.byteOffset;
}

std::vector<std::uint32_t> readIndices(Builder& b, const tinygltf::Accessor& a) {
  const unsigned char* p = accessorBytes(b, a);
  const std::size_t size = elementBytes(a);
  std::vector<std::uint32_t> idx(a.count);
  for (std::size_t i = 0; i < a.count; ++i) {
    if (size == 4) {
      std::memcpy(&idx[i], p + 4 * i, 4);
    } else if (size == 2) {
      std::uint16_t v;
      std::memcpy(&v, p + 2 * i, 2);
      idx[i] = v;
    } else {
      idx[i] = p[i];
    }
  }
  return idx;
}

void writeIndices(Builder& b, const tinygltf::Accessor& a, const std::vector<std::uint32_t>& idx) {
  unsigned char* p = accessorBytes(b, a);
  const std::size_t size = elementBytes(a);
  for (std::size_t i = 0; i < idx.size() && i < a.count; ++i) {
    if (size == 4) {
      std::memcpy(p + 4 * i, &idx[i], 4);
    } else if (size == 2) {
      auto v = static_cast<std::uint16_t>(idx[i]);
      std::memcpy(p + 2 * i, &v, 2);
    } else {
      p[i] = static_cast<unsigned char>(idx[i]);
    }
  }
}

namespace {

// Bits kept by the lossy filters. Unit: bits of mantissa / of each encoded component.
constexpr int kExpBits = 16;       // deltas that do not fit the position grid, translations, scales
constexpr int kOctBits = 8;        // normals (8-bit octahedral)
constexpr int kQuatBits = 12;      // rotations
constexpr unsigned kVertexCacheSize = 16;  // Unit: vertices (the FIFO cache the order is made for)
// Normal deltas beyond [-1, 1] (an eyelid that closes turns its normals by up to 180 degrees):
// floats whose mantissa keeps what a normalized byte would (8 bits of the largest component).
constexpr int kNormalDeltaBits = 8;
// Positions on an integer grid over each mesh's bounding box (KHR_mesh_quantization: unsigned
// shorts, the grid's scale and origin in a node of their own). Unit: bits per component; 14 bits
// put a point within 1/32766 of the mesh's largest extent, as gltfpack's default does.
constexpr int kPositionBits = 14;
constexpr double kPositionSteps = (1 << kPositionBits) - 1;  // Unit: grid steps across the extent
constexpr double kShortMax = 32767;                           // Unit: largest signed short
constexpr double kByteMax = 127;                              // Unit: largest signed byte

enum class Role { kOther, kTriangleIndices, kIndices, kPosition, kNormal, kTexcoord, kColor, kTargetPosition,
                  kTargetNormal, kTargetOther, kTimes, kWeights, kTranslation, kRotation, kScale };

// A mesh's position grid: local point p is stored as round((p - origin) / step).
struct Grid {
  double origin[3] = {0, 0, 0};
  double step = 1;  // Unit: the mesh's length units per grid step
};

struct Encoded {
  std::vector<unsigned char> raw;   // the uncompressed layout (what the fallback view describes)
  std::vector<unsigned char> data;  // compressed
  std::size_t stride = 0, count = 0;
  const char* mode = "ATTRIBUTES";
  const char* filter = nullptr;
};

const float* floats(Builder& b, const tinygltf::Accessor& a) {
  return reinterpret_cast<const float*>(accessorBytes(b, a));
}

bool encodeVertices(Encoded& e) {
  e.data.resize(meshopt_encodeVertexBufferBound(e.count, e.stride));
  std::size_t n = meshopt_encodeVertexBuffer(e.data.data(), e.data.size(), e.raw.data(), e.count, e.stride);
  e.data.resize(n);
  return n > 0;
}

// Floats with the exponential filter (a 16-bit mantissa per component, each vertex its own
// exponent): what no integer grid fits. (KHR_animation_pointer outputs may be VEC4: a baseColorFactor.)
bool exponential(Encoded& e, const tinygltf::Accessor& a, const float* f, int bits = kExpBits) {
  std::size_t comps = a.type == TINYGLTF_TYPE_SCALAR ? 1 : a.type == TINYGLTF_TYPE_VEC2 ? 2 : a.type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
  e.stride = 4 * comps;
  e.raw.resize(a.count * e.stride);
  meshopt_encodeFilterExp(e.raw.data(), a.count, e.stride, bits, f);
  e.filter = "EXPONENTIAL";
  return encodeVertices(e);
}

// Vertex order for the codecs (meshoptimizer's vertex cache and fetch optimizers): each TRIANGLES
// primitive's triangles reordered for a FIFO post-transform cache, then its vertices in the order
// the triangles first use them, every attribute and morph target permuted alike. The FIFO
// optimizer rather than the default one: on the corpus's three largest files it took 7-30 ms
// less, and the files came out 9 % smaller, 3 % and 2 % larger (921 -> 838, 396 -> 408 and
// 415 -> 423 KB; bench/corpus_convert_bench.sh). Index deltas become
// small and neighbouring vertices neighbours in each stream, which is what both codecs compress.
// Vertices no triangle uses are dropped. A primitive that shares an accessor with another is left
// as it is. Returns the primitives reordered.
std::size_t reorderVertices(Builder& b) {
  auto& model = b.model;
  std::vector<int> uses(model.accessors.size(), 0);
  auto each = [](const tinygltf::Primitive& p, auto&& fn) {
    for (const auto& [name, a] : p.attributes) fn(a);
    for (const auto& t : p.targets)
      for (const auto& [name, a] : t) fn(a);
  };
  for (const auto& mesh : model.meshes)
    for (const auto& p : mesh.primitives) {
      if (p.indices >= 0) ++uses[static_cast<std::size_t>(p.indices)];
      each(p, [&](int a) { ++uses[static_cast<std::size_t>(a)]; });
    }
  std::size_t done = 0;
  for (auto& mesh : model.meshes)
    for (auto& p : mesh.primitives) {
      if (p.mode != TINYGLTF_MODE_TRIANGLES || p.indices < 0) continue;
      tinygltf::Accessor& ia = model.accessors[static_cast<std::size_t>(p.indices)];
      if (ia.bufferView < 0 || ia.sparse.isSparse || uses[static_cast<std::size_t>(p.indices)] != 1) continue;
      auto pos = p.attributes.find("POSITION");
      if (pos == p.attributes.end()) continue;
      const std::size_t vertices = model.accessors[static_cast<std::size_t>(pos->second)].count;
      bool ok = vertices > 0;
      each(p, [&](int a) {
        const tinygltf::Accessor& x = model.accessors[static_cast<std::size_t>(a)];
        ok = ok && uses[static_cast<std::size_t>(a)] == 1 && !x.sparse.isSparse && x.count == vertices &&
             (x.bufferView < 0 || model.bufferViews[static_cast<std::size_t>(x.bufferView)].byteStride == 0 ||
              model.bufferViews[static_cast<std::size_t>(x.bufferView)].byteStride == elementBytes(x));
      });
      if (!ok) continue;
      if (ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT && ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)
        continue;
      std::vector<std::uint32_t> idx = readIndices(b, ia);
      for (std::uint32_t i : idx) ok = ok && i < vertices;
      if (!ok || idx.size() % 3) continue;
      meshopt_optimizeVertexCacheFifo(idx.data(), idx.data(), idx.size(), vertices, kVertexCacheSize);
      std::vector<unsigned> remap(vertices);
      std::size_t kept = meshopt_optimizeVertexFetchRemap(remap.data(), idx.data(), idx.size(), vertices);
      meshopt_remapIndexBuffer(idx.data(), idx.data(), idx.size(), remap.data());
      writeIndices(b, ia, idx);
      each(p, [&](int ai) {
        tinygltf::Accessor& x = model.accessors[static_cast<std::size_t>(ai)];
        x.count = kept;
        if (x.bufferView < 0) return;
        const std::size_t size = elementBytes(x);
        unsigned char* d = accessorBytes(b, x);
        std::vector<unsigned char> moved(kept * size);
        meshopt_remapVertexBuffer(moved.data(), d, vertices, size, remap.data());
        std::memcpy(d, moved.data(), moved.size());
        // Bounds over the vertices kept (glTF requires POSITION's to be exact).
        if (!x.minValues.empty() && x.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
          setBounds(x, size / 4, kept * (size / 4), [d](std::size_t i) {
            float v;
            std::memcpy(&v, d + 4 * i, 4);
            return static_cast<double>(v);
          });
      });
      ++done;
    }
  return done;
}

}  // namespace

bool meshoptCompress(Builder& b, DiagnosticSink& sink) {
  auto& model = b.model;
  reorderVertices(b);
  std::vector<Role> role(model.accessors.size(), Role::kOther);
  for (const auto& mesh : model.meshes)
    for (const auto& p : mesh.primitives) {
      if (p.indices >= 0) role[static_cast<std::size_t>(p.indices)] = p.mode == TINYGLTF_MODE_TRIANGLES ? Role::kTriangleIndices : Role::kIndices;
      for (const auto& [name, a] : p.attributes) {
        Role r = name == "POSITION" ? Role::kPosition : name == "NORMAL" ? Role::kNormal : name == "TEXCOORD_0" ? Role::kTexcoord
                 : name == "COLOR_0" ? Role::kColor : Role::kOther;
        role[static_cast<std::size_t>(a)] = r;
      }
      for (const auto& t : p.targets)
        for (const auto& [name, a] : t)
          role[static_cast<std::size_t>(a)] = name == "POSITION" ? Role::kTargetPosition
                                              : name == "NORMAL" ? Role::kTargetNormal : Role::kTargetOther;
    }
  for (const auto& anim : model.animations) {
    for (const auto& ch : anim.channels) {
      const auto& s = anim.samplers[static_cast<std::size_t>(ch.sampler)];
      role[static_cast<std::size_t>(s.input)] = Role::kTimes;
      Role r = ch.target_path == "weights" ? Role::kWeights : ch.target_path == "rotation" ? Role::kRotation
               : ch.target_path == "translation" ? Role::kTranslation : Role::kScale;
      role[static_cast<std::size_t>(s.output)] = r;
    }
  }
  // The position grids, one per mesh (its primitives share the node that undoes the grid). A mesh
  // whose positions are not plain float accessors of its own keeps them as floats.
  std::vector<int> mesh_of_accessor(model.accessors.size(), -1);
  std::vector<bool> shared(model.accessors.size(), false);
  for (std::size_t mi = 0; mi < model.meshes.size(); ++mi)
    for (const auto& p : model.meshes[mi].primitives) {
      std::vector<int> used;
      for (const auto& [name, a] : p.attributes)
        if (name == "POSITION") used.push_back(a);
      for (const auto& t : p.targets)
        for (const auto& [name, a] : t)
          if (name == "POSITION") used.push_back(a);
      for (int a : used) {
        auto ua = static_cast<std::size_t>(a);
        if (mesh_of_accessor[ua] >= 0 && mesh_of_accessor[ua] != static_cast<int>(mi)) shared[ua] = true;
        mesh_of_accessor[ua] = static_cast<int>(mi);
      }
    }
  std::vector<bool> gridded(model.meshes.size(), false);
  std::vector<Grid> grid(model.meshes.size());
  for (std::size_t mi = 0; mi < model.meshes.size(); ++mi) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    bool ok = !model.meshes[mi].primitives.empty();
    for (const auto& p : model.meshes[mi].primitives) {
      auto it = p.attributes.find("POSITION");
      if (it == p.attributes.end()) {
        ok = false;
        break;
      }
      const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(it->second)];
      if (a.bufferView < 0 || a.sparse.isSparse || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT ||
          shared[static_cast<std::size_t>(it->second)]) {
        ok = false;
        break;
      }
      const float* f = floats(b, a);
      for (std::size_t i = 0; i < a.count * 3; ++i) {
        lo[i % 3] = std::min(lo[i % 3], static_cast<double>(f[i]));
        hi[i % 3] = std::max(hi[i % 3], static_cast<double>(f[i]));
      }
      for (const auto& t : p.targets) {
        auto ti = t.find("POSITION");
        if (ti == t.end()) continue;
        const tinygltf::Accessor& d = model.accessors[static_cast<std::size_t>(ti->second)];
        // A target without data (all zero) is zero on any grid.
        if (d.sparse.isSparse || (d.bufferView >= 0 && (d.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT ||
                                                        shared[static_cast<std::size_t>(ti->second)])))
          ok = false;
      }
    }
    if (!ok) continue;
    double extent = 0;
    for (int k = 0; k < 3; ++k) extent = std::max(extent, hi[k] - lo[k]);
    Grid& g = grid[mi];
    for (int k = 0; k < 3; ++k) g.origin[k] = lo[k];
    g.step = extent > 0 ? extent / kPositionSteps : 1;
    gridded[mi] = true;
  }
  auto gridOf = [&](std::size_t ai) -> const Grid* {
    int mi = mesh_of_accessor[ai];
    return mi >= 0 && gridded[static_cast<std::size_t>(mi)] ? &grid[static_cast<std::size_t>(mi)] : nullptr;
  };
  auto boundsOf = [](tinygltf::Accessor& a, const std::vector<double>& q) {
    setBounds(a, 3, q.size(), [&q](std::size_t i) { return q[i]; });
  };

  // Each accessor with its own dense view is re-encoded; everything else is copied as it is.
  ByteBuffer out;
  std::size_t fallback = 0;
  std::vector<bool> view_done(model.bufferViews.size(), false);
  std::vector<tinygltf::BufferView> views = model.bufferViews;
  auto align = [](ByteBuffer& v) {
    while (v.size() % 4) v.push_back(0);
  };
  for (std::size_t ai = 0; ai < model.accessors.size(); ++ai) {
    tinygltf::Accessor& a = model.accessors[ai];
    if (a.bufferView < 0 || a.sparse.isSparse || role[ai] == Role::kOther) continue;
    std::size_t vi = static_cast<std::size_t>(a.bufferView);
    if (view_done[vi]) continue;
    Encoded e;
    e.count = a.count;
    const float* f = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ? floats(b, a) : nullptr;
    switch (role[ai]) {
      case Role::kTriangleIndices:
      case Role::kIndices: {
        std::vector<std::uint32_t> idx = readIndices(b, a);
        const unsigned char* p = accessorBytes(b, a);
        const std::size_t isz = elementBytes(a);
        e.stride = isz;
        e.raw.assign(p, p + a.count * isz);
        bool tri = role[ai] == Role::kTriangleIndices;
        e.mode = tri ? "TRIANGLES" : "INDICES";
        std::size_t vertex_count = 0;
        for (std::uint32_t i : idx) vertex_count = std::max<std::size_t>(vertex_count, i + 1);
        e.data.resize(tri ? meshopt_encodeIndexBufferBound(a.count, vertex_count)
                          : meshopt_encodeIndexSequenceBound(a.count, vertex_count));
        std::size_t n = tri ? meshopt_encodeIndexBuffer(e.data.data(), e.data.size(), idx.data(), a.count)
                            : meshopt_encodeIndexSequence(e.data.data(), e.data.size(), idx.data(), a.count);
        e.data.resize(n);
        if (n == 0) return sink.error({}, "meshopt: index encoding failed"), false;
        break;
      }
      case Role::kNormal: {
        // KHR_mesh_quantization: NORMAL as normalized signed bytes, 4 per vertex (octahedral filter).
        std::vector<float> in(a.count * 4, 0.0f);
        for (std::size_t i = 0; i < a.count; ++i) std::memcpy(&in[4 * i], f + 3 * i, 12);
        e.stride = 4;
        e.raw.resize(a.count * 4);
        meshopt_encodeFilterOct(e.raw.data(), a.count, 4, kOctBits, in.data());
        e.filter = "OCTAHEDRAL";
        a.componentType = TINYGLTF_COMPONENT_TYPE_BYTE;
        a.normalized = true;
        if (!encodeVertices(e)) return false;
        break;
      }
      case Role::kTexcoord: {
        bool unit = true;
        for (std::size_t i = 0; i < a.count * 2; ++i) unit = unit && f[i] >= 0 && f[i] <= 1;
        if (unit) {  // normalized unsigned shorts: 1/65535 steps
          e.stride = 4;
          e.raw.resize(a.count * 4);
          for (std::size_t i = 0; i < a.count * 2; ++i) {
            auto q = static_cast<std::uint16_t>(std::lround(f[i] * 65535.0));
            std::memcpy(&e.raw[2 * i], &q, 2);
          }
          a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
          a.normalized = true;
        } else {
          e.stride = 8;
          e.raw.resize(a.count * 8);
          meshopt_encodeFilterExp(e.raw.data(), a.count, 8, kExpBits, f);
          e.filter = "EXPONENTIAL";
        }
        if (!encodeVertices(e)) return false;
        break;
      }
      case Role::kColor: {  // normalized unsigned bytes, padded to 4 per vertex
        e.stride = 4;
        e.raw.assign(a.count * 4, 0);
        for (std::size_t i = 0; i < a.count; ++i)
          for (int k = 0; k < 3; ++k)
            e.raw[4 * i + static_cast<std::size_t>(k)] =
                static_cast<unsigned char>(std::lround(std::clamp(f[3 * i + static_cast<std::size_t>(k)], 0.0f, 1.0f) * 255));
        a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
        a.normalized = true;
        if (!encodeVertices(e)) return false;
        break;
      }
      case Role::kPosition:
      case Role::kTargetPosition: {
        const Grid* g = gridOf(ai);
        if (!g) {
          if (!exponential(e, a, f)) return false;
          break;
        }
        // Base points on the grid (unsigned shorts); deltas in grid steps (signed shorts, which
        // KHR_mesh_quantization allows for morph targets), a delta of more than 32767 steps (twice
        // the mesh's extent) keeps floats in grid units.
        bool base = role[ai] == Role::kPosition;
        std::vector<double> q(a.count * 3);
        bool fits = true;
        for (std::size_t i = 0; i < a.count * 3; ++i) {
          double v = base ? (f[i] - g->origin[i % 3]) / g->step : f[i] / g->step;
          q[i] = std::round(v);
          fits = fits && std::abs(q[i]) <= kShortMax;
        }
        if (!fits) {
          std::vector<float> grid_units(a.count * 3);
          for (std::size_t i = 0; i < a.count * 3; ++i) grid_units[i] = static_cast<float>(f[i] / g->step);
          e.stride = 12;
          e.raw.resize(a.count * 12);
          meshopt_encodeFilterExp(e.raw.data(), a.count, 12, kExpBits, grid_units.data());
          e.filter = "EXPONENTIAL";
          for (std::size_t i = 0; i < a.count * 3; ++i) q[i] = grid_units[i];
          boundsOf(a, q);
          if (!encodeVertices(e)) return false;
          break;
        }
        e.stride = 8;  // three shorts padded to 8 bytes (the codec's stride is a multiple of 4)
        e.raw.assign(a.count * 8, 0);
        for (std::size_t i = 0; i < a.count; ++i)
          for (std::size_t k = 0; k < 3; ++k) {
            auto v = static_cast<long>(q[3 * i + k]);
            if (base) {
              auto u = static_cast<std::uint16_t>(v);
              std::memcpy(&e.raw[8 * i + 2 * k], &u, 2);
            } else {
              auto sv = static_cast<std::int16_t>(v);
              std::memcpy(&e.raw[8 * i + 2 * k], &sv, 2);
            }
          }
        a.componentType = base ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_SHORT;
        a.normalized = false;
        boundsOf(a, q);
        if (!encodeVertices(e)) return false;
        break;
      }
      case Role::kTargetNormal: {
        // Normal deltas as normalized signed bytes (1/127 steps) when every component is within
        // [-1, 1], as a difference of unit vectors mostly is; else floats.
        bool unit = true;
        for (std::size_t i = 0; i < a.count * 3; ++i) unit = unit && std::abs(f[i]) <= 1.0f;
        if (!unit) {
          if (!exponential(e, a, f, kNormalDeltaBits)) return false;
          break;
        }
        e.stride = 4;
        e.raw.assign(a.count * 4, 0);
        for (std::size_t i = 0; i < a.count; ++i)
          for (std::size_t k = 0; k < 3; ++k) {
            auto sv = static_cast<std::int8_t>(std::lround(f[3 * i + k] * kByteMax));
            std::memcpy(&e.raw[4 * i + k], &sv, 1);
          }
        a.componentType = TINYGLTF_COMPONENT_TYPE_BYTE;
        a.normalized = true;
        a.minValues.clear();
        a.maxValues.clear();
        if (!encodeVertices(e)) return false;
        break;
      }
      case Role::kWeights: {
        // Weights as normalized signed shorts (1/32767 steps, far below the weight reduction
        // tolerance) when every key is within [-1, 1]; weights are unbounded (paper, section 3),
        // so a track beyond that keeps floats.
        bool unit = true;
        for (std::size_t i = 0; i < a.count; ++i) unit = unit && std::abs(f[i]) <= 1.0f;
        if (!unit) {
          if (!exponential(e, a, f)) return false;
          break;
        }
        e.stride = 2;
        e.raw.resize(a.count * 2);
        for (std::size_t i = 0; i < a.count; ++i) {
          auto sv = static_cast<std::int16_t>(std::lround(f[i] * kShortMax));
          std::memcpy(&e.raw[2 * i], &sv, 2);
        }
        a.componentType = TINYGLTF_COMPONENT_TYPE_SHORT;
        a.normalized = true;
        a.minValues.clear();
        a.maxValues.clear();
        // The vertex codec works on 4-byte multiples: the track is encoded as pairs of keys.
        if (a.count % 2) e.raw.resize(e.raw.size() + 2, 0);
        e.stride = 4;
        e.count = e.raw.size() / 4;
        if (!encodeVertices(e)) return false;
        break;
      }
      case Role::kRotation: {  // normalized shorts with the quaternion filter
        e.stride = 8;
        e.raw.resize(a.count * 8);
        meshopt_encodeFilterQuat(e.raw.data(), a.count, 8, kQuatBits, f);
        e.filter = "QUATERNION";
        a.componentType = TINYGLTF_COMPONENT_TYPE_SHORT;
        a.normalized = true;
        if (!encodeVertices(e)) return false;
        break;
      }
      case Role::kTimes: {  // exact
        e.stride = 4;
        e.raw.assign(reinterpret_cast<const unsigned char*>(f), reinterpret_cast<const unsigned char*>(f) + a.count * 4);
        if (!encodeVertices(e)) return false;
        break;
      }
      default: {  // floats: translations, scales, pointer values, what does not fit a grid
        if (!exponential(e, a, f)) return false;
        break;
      }
    }
    // The view now lives in the fallback buffer (index 1 once the BIN buffer is inserted first),
    // its compressed bytes in buffer 0.
    align(out);
    tinygltf::BufferView& v = views[vi];
    while (fallback % 4) ++fallback;
    v.buffer = 1;
    v.byteOffset = fallback;
    v.byteLength = e.raw.size();
    if (role[ai] != Role::kTriangleIndices && role[ai] != Role::kIndices && role[ai] != Role::kTimes &&
        role[ai] != Role::kWeights && role[ai] != Role::kTranslation && role[ai] != Role::kRotation &&
        role[ai] != Role::kScale)
      v.byteStride = e.stride;  // vertex attributes
    else
      v.byteStride = 0;
    fallback += e.raw.size();
    b.meshopt_views.push_back({static_cast<int>(vi), out.size(), e.data.size(), e.stride, e.count, e.mode,
                               e.filter ? e.filter : ""});
    out.append(e.data.data(), e.data.size());
    view_done[vi] = true;
  }
  // Views that were not re-encoded (images, sparse parts) keep their bytes in buffer 0.
  for (std::size_t vi = 0; vi < views.size(); ++vi) {
    if (view_done[vi]) continue;
    align(out);
    const tinygltf::BufferView& src = model.bufferViews[vi];
    views[vi].byteOffset = out.size();
    out.append(b.bin.data() + src.byteOffset, src.byteLength);
  }
  model.bufferViews = views;
  b.bin = std::move(out);
  // Each node of a gridded mesh hands the mesh to a child that undoes the grid (translation to the
  // grid's origin, uniform scale by its step: KHR_mesh_quantization's dequantization transform;
  // uniform, so normals keep their directions). The node keeps its own transform, animation and
  // children; the morph weights move with the mesh, and so do the channels that drive them.
  std::vector<int> holder(model.nodes.size(), -1);
  const std::size_t first_new = model.nodes.size();
  for (std::size_t ni = 0; ni < first_new; ++ni) {
    int mi = model.nodes[ni].mesh;
    if (mi < 0 || !gridded[static_cast<std::size_t>(mi)]) continue;
    const Grid& g = grid[static_cast<std::size_t>(mi)];
    tinygltf::Node child;
    child.mesh = mi;
    child.translation = {g.origin[0], g.origin[1], g.origin[2]};
    child.scale = {g.step, g.step, g.step};
    child.weights = std::move(model.nodes[ni].weights);
    model.nodes[ni].weights.clear();
    model.nodes[ni].mesh = -1;
    holder[ni] = static_cast<int>(model.nodes.size());
    model.nodes[ni].children.push_back(holder[ni]);
    model.nodes.push_back(std::move(child));
  }
  for (auto& anim : model.animations)
    for (auto& ch : anim.channels)
      if (ch.target_path == "weights" && ch.target_node >= 0 && holder[static_cast<std::size_t>(ch.target_node)] >= 0)
        ch.target_node = holder[static_cast<std::size_t>(ch.target_node)];
  tinygltf::Buffer fb;
  fb.data.clear();
  tinygltf::Value::Object fext;
  fext["fallback"] = tinygltf::Value(true);
  fb.extensions["EXT_meshopt_compression"] = tinygltf::Value(fext);
  model.buffers.push_back(fb);  // becomes buffer 1 when finish() puts the BIN buffer first
  b.fallback_bytes = fallback;
  for (const char* ext : {"EXT_meshopt_compression", "KHR_mesh_quantization"}) {
    model.extensionsUsed.push_back(ext);
    model.extensionsRequired.push_back(ext);
  }
  return true;
}

}  // namespace iface::gltf_detail
