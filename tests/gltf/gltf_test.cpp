// The glTF exporter read back with tinygltf (a second reader), values checked by hand.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>

#include "exporters/gltf/gltf.h"
#include "iface/anim/timeline.h"
#include "iface/base/file_io.h"
#include "support/test_support.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

struct Exported {
  tinygltf::Model model;
  GltfReport report;
  DiagnosticSink sink;
  std::string bytes;
};

// A .glb's bytes read back by tinygltf (a failure is a test failure, with tinygltf's message).
tinygltf::Model loadGlb(const std::string& bytes) {
  tinygltf::Model model;
  tinygltf::TinyGLTF io;
  std::string err, warn;
  EXPECT_TRUE(io.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                      static_cast<unsigned>(bytes.size())))
      << err;
  return model;
}

Exported convert(const std::string& vrml, GltfOptions opts = {}) {
  Exported e;
  auto p = test::parse("#VRML V2.0 utf8\n" + vrml);
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_TRUE(sceneToGltf(*p.scene, opts, e.bytes, &e.report, e.sink)) << e.sink.formatAll();
  e.model = loadGlb(e.bytes);
  // Every file these tests make is also checked by the Khronos validator: gltf_tools_test runs
  // this program with IFACE_GLTF_TEST_OUT set and validates what it leaves there.
  static int counter = 0;
  if (const char* dir = std::getenv("IFACE_GLTF_TEST_OUT"))
    test::writeText(std::string(dir) + "/t" + std::to_string(counter++) + ".glb", e.bytes);
  return e;
}

template <class T>
std::vector<T> read(const tinygltf::Model& m, int accessor) {
  const auto& a = m.accessors[static_cast<std::size_t>(accessor)];
  const auto& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  const auto& b = m.buffers[static_cast<std::size_t>(v.buffer)];
  std::size_t comps = a.type == TINYGLTF_TYPE_SCALAR ? 1 : a.type == TINYGLTF_TYPE_VEC2 ? 2 : a.type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
  std::vector<T> out(a.count * comps);
  std::memcpy(out.data(), b.data.data() + v.byteOffset + a.byteOffset, out.size() * sizeof(T));
  return out;
}

std::vector<std::uint32_t> indices(const tinygltf::Model& m, int accessor) {
  const auto& a = m.accessors[static_cast<std::size_t>(accessor)];
  std::vector<std::uint32_t> out;
  if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
    for (std::uint16_t i : read<std::uint16_t>(m, accessor)) out.push_back(i);
  } else {
    out = read<std::uint32_t>(m, accessor);
  }
  return out;
}

// A point through a glTF node's TRS: T * R * S * p.
Vec3 applyNode(const tinygltf::Node& n, Vec3 p) {
  if (n.scale.size() == 3) p = mul(p, Vec3(float(n.scale[0]), float(n.scale[1]), float(n.scale[2])));
  if (n.rotation.size() == 4) {
    Quat q{n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]};
    p = q.rotate(p);
  }
  if (n.translation.size() == 3) p += Vec3(float(n.translation[0]), float(n.translation[1]), float(n.translation[2]));
  return p;
}

TEST(Gltf, ConcavePolygonsAndTexCoordFlip) {
  // An L of area 3 (convex FALSE) with texture coordinates; t is flipped to v = 1 - t.
  auto e = convert(
      "Shape { appearance Appearance { texture PixelTexture { image 1 1 3 0xFF0000 } }\n"
      "geometry IndexedFaceSet { convex FALSE solid FALSE\n"
      "  coord Coordinate { point [ 0 0 0, 2 0 0, 2 1 0, 1 1 0, 1 2 0, 0 2 0 ] } coordIndex [ 0 1 2 3 4 5 ]\n"
      "  texCoord TextureCoordinate { point [ 0 0, 1 0, 1 0.5, 0.5 0.5, 0.5 1, 0 1 ] } } }\n");
  ASSERT_EQ(e.model.meshes.size(), 1u);
  const auto& prim = e.model.meshes[0].primitives[0];
  auto pos = read<float>(e.model, prim.attributes.at("POSITION"));
  auto uv = read<float>(e.model, prim.attributes.at("TEXCOORD_0"));
  auto idx = indices(e.model, prim.indices);
  ASSERT_EQ(idx.size(), 12u);  // 4 triangles
  double area = 0;
  for (std::size_t t = 0; t < idx.size(); t += 3) {
    Vec3 a(pos[3 * idx[t]], pos[3 * idx[t] + 1], pos[3 * idx[t] + 2]);
    Vec3 b(pos[3 * idx[t + 1]], pos[3 * idx[t + 1] + 1], pos[3 * idx[t + 1] + 2]);
    Vec3 c(pos[3 * idx[t + 2]], pos[3 * idx[t + 2] + 1], pos[3 * idx[t + 2] + 2]);
    area += 0.5 * length(cross(b - a, c - a));
  }
  EXPECT_NEAR(area, 3.0, 1e-5);
  // The corner at (1, 2, 0) has (s, t) = (0.5, 1): (u, v) = (0.5, 0).
  for (std::size_t v = 0; v < pos.size() / 3; ++v)
    if (pos[3 * v] == 1 && pos[3 * v + 1] == 2) {
      EXPECT_EQ(uv[2 * v], 0.5f);
      EXPECT_EQ(uv[2 * v + 1], 0.0f);
    }
  EXPECT_TRUE(e.model.materials[0].doubleSided);  // solid FALSE
  EXPECT_EQ(e.model.images.size(), 1u);
  EXPECT_EQ(e.model.images[0].mimeType, "image/png");
}

TEST(Gltf, TransformWithCenterIsOneNode) {
  // T = (1,0,0), R = 90 degrees about Z, C = (1,0,0): the point (2,0,0) goes to
  // -C (1,0,0), R (0,1,0), +C (1,1,0), +T (2,1,0).
  auto e = convert("DEF T Transform { translation 1 0 0 rotation 0 0 1 1.5707963 center 1 0 0 children Shape { geometry Box {} } }\n");
  const tinygltf::Node* t = nullptr;
  for (const auto& n : e.model.nodes)
    if (n.name == "T") t = &n;
  ASSERT_NE(t, nullptr);
  Vec3 q = applyNode(*t, {2, 0, 0});
  EXPECT_NEAR(q.x, 2, 1e-5);
  EXPECT_NEAR(q.y, 1, 1e-5);
  EXPECT_NEAR(q.z, 0, 1e-5);
}

TEST(Gltf, ScaleOrientationUsesExtraNodes) {
  // scale (2,1,1) along an axis turned 90 degrees about Z (scaleOrientation): it stretches Y.
  // The point (0,1,0): -C, SR^-1 (1,0,0), S (2,0,0), SR (0,2,0), C, R = identity, T = (0,0,5).
  auto e = convert("DEF T Transform { translation 0 0 5 scale 2 1 1 scaleOrientation 0 0 1 1.5707963\n"
                   "children Shape { geometry Box {} } }\n");
  std::map<std::string, const tinygltf::Node*> by;
  for (const auto& n : e.model.nodes) by[n.name] = &n;
  ASSERT_TRUE(by.count("T") && by.count("T_scale") && by.count("T_uncenter"));
  Vec3 p = applyNode(*by["T"], applyNode(*by["T_scale"], applyNode(*by["T_uncenter"], {0, 1, 0})));
  EXPECT_NEAR(p.x, 0, 1e-5);
  EXPECT_NEAR(p.y, 2, 1e-5);
  EXPECT_NEAR(p.z, 5, 1e-5);
}

TEST(Gltf, UseSharesMeshesAndDefNamesNameThings) {
  auto e = convert("DEF A Transform { children DEF S Shape { geometry DEF Ball Sphere {} } }\n"
                   "DEF B Transform { translation 3 0 0 children USE S }\n");
  EXPECT_EQ(e.model.meshes.size(), 1u);
  int with_mesh = 0;
  for (const auto& n : e.model.nodes) with_mesh += n.mesh == 0;
  EXPECT_EQ(with_mesh, 2);
  EXPECT_EQ(e.model.meshes[0].name, "Ball");
}

TEST(Gltf, MaterialMapping) {
  auto e = convert("Shape { appearance Appearance { material Material { diffuseColor 0.5 0.25 1 transparency 0.25 "
                   "shininess 0.2 emissiveColor 0.1 0 0 } } geometry Box {} }\n"
                   "Shape { geometry Cone {} }\n");
  ASSERT_EQ(e.model.materials.size(), 2u);
  const auto& m = e.model.materials[0];
  // VRML colours are sRGB, glTF's factors linear: c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055)^2.4
  // (IEC 61966-2-1), worked by hand: 0.5 -> 0.526066^2.4 = exp(2.4 ln 0.526066) = exp(-1.541570)
  // = 0.214041; 0.25 -> 0.289100^2.4 = exp(-2.978371) = 0.050876; 1 -> 1. Alpha is not a colour.
  ASSERT_EQ(m.pbrMetallicRoughness.baseColorFactor.size(), 4u);
  EXPECT_NEAR(m.pbrMetallicRoughness.baseColorFactor[0], 0.214041, 1e-6);
  EXPECT_NEAR(m.pbrMetallicRoughness.baseColorFactor[1], 0.050876, 1e-6);
  EXPECT_NEAR(m.pbrMetallicRoughness.baseColorFactor[2], 1.0, 1e-7);
  EXPECT_NEAR(m.pbrMetallicRoughness.baseColorFactor[3], 0.75, 1e-7);
  EXPECT_EQ(m.alphaMode, "BLEND");
  EXPECT_EQ(m.pbrMetallicRoughness.metallicFactor, 0.0);
  // shininess 0.2: n = 25.6, roughness = sqrt(sqrt(2 / 27.6)) = 0.518838...
  EXPECT_NEAR(m.pbrMetallicRoughness.roughnessFactor, 0.518838, 1e-5);
  // 0.1 -> 0.146919^2.4 = exp(-4.602893) = 0.010023.
  EXPECT_NEAR(m.emissiveFactor[0], 0.010023, 1e-6);
  // No Material: drawn unlit (clause 6.5).
  EXPECT_TRUE(e.model.materials[1].extensions.count("KHR_materials_unlit"));
}

TEST(Gltf, LinesPointsAndWarnings) {
  auto e = convert("Shape { geometry IndexedLineSet { coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0 ] } coordIndex [ 0 1 2 ] } }\n"
                   "Shape { geometry PointSet { coord Coordinate { point [ 0 0 0, 1 0 0 ] } } }\n"
                   "DEF Clock TimeSensor {}\nShape { geometry Text { string \"hi\" } }\n");
  ASSERT_EQ(e.model.meshes.size(), 2u);
  EXPECT_EQ(e.model.meshes[0].primitives[0].mode, TINYGLTF_MODE_LINE);
  EXPECT_EQ(indices(e.model, e.model.meshes[0].primitives[0].indices), (std::vector<std::uint32_t>{0, 1, 1, 2}));
  EXPECT_EQ(e.model.meshes[1].primitives[0].mode, TINYGLTF_MODE_POINTS);
  std::string all = e.sink.formatAll();
  EXPECT_THAT(all, ::testing::HasSubstr("test.wrl:4:11: warning: TimeSensor 'Clock' is not carried into glTF: glTF has no equivalent"));
  EXPECT_THAT(all, ::testing::HasSubstr("test.wrl:5:18: warning: Text is not carried into glTF"));
  EXPECT_EQ(e.report.not_carried["TimeSensor"], 1u);
  EXPECT_EQ(e.report.not_carried["Text"], 1u);
}

TEST(Gltf, VertexSplitByCreaseAndColors) {
  // A cube with creaseAngle 0.1 (below its 90-degree edges: flat, but a crease angle is given, so
  // the normals are written): 24 vertices; per-face colours.
  auto e = convert("Shape { geometry IndexedFaceSet { creaseAngle 0.1 colorPerVertex FALSE color Color { color [ 1 0 0, 0 1 0, 0 0 1, 1 1 0, 0 1 1, 1 0 1 ] }\n"
                   "coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0 0 1, 1 0 1, 1 1 1, 0 1 1 ] }\n"
                   "coordIndex [ 0 3 2 1 -1 4 5 6 7 -1 0 1 5 4 -1 2 3 7 6 -1 1 2 6 5 -1 0 4 7 3 ] } }\n");
  const auto& prim = e.model.meshes[0].primitives[0];
  EXPECT_EQ(e.model.accessors[static_cast<std::size_t>(prim.attributes.at("POSITION"))].count, 24u);
  auto col = read<float>(e.model, prim.attributes.at("COLOR_0"));
  auto nrm = read<float>(e.model, prim.attributes.at("NORMAL"));
  // Face 0 (z = 0, facing -Z) is red.
  for (std::size_t v = 0; v < col.size() / 3; ++v)
    if (nrm[3 * v + 2] < -0.5f) {
      EXPECT_EQ(col[3 * v], 1.0f);
      EXPECT_EQ(col[3 * v + 1], 0.0f);
    }
  // The base colour factor is white when colours are given (they replace diffuseColor).
  EXPECT_EQ(e.model.materials[0].pbrMetallicRoughness.baseColorFactor[0], 1.0);
}

// Flat faces (no normals given, creaseAngle 0 or normalPerVertex FALSE) are written without
// NORMAL when every triangle lies in its face's plane: glTF viewers then compute each triangle's
// normal (glTF 2.0 section 3.7.2.1), the same picture with vertices shared across faces. A face
// that is not planar, or smoothing, keeps the normals.
TEST(Gltf, FlatFacesAreWrittenWithoutNormals) {
  const std::string cube = "coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0 0 1, 1 0 1, 1 1 1, 0 1 1 ] }\n"
                           "coordIndex [ 0 3 2 1 -1 4 5 6 7 -1 0 1 5 4 -1 2 3 7 6 -1 1 2 6 5 -1 0 4 7 3 ]";
  for (const char* flat : {"", "normalPerVertex FALSE"}) {
    SCOPED_TRACE(flat);
    auto e = convert(std::string("Shape { geometry IndexedFaceSet { ") + flat + " " + cube + " } }\n");
    const auto& prim = e.model.meshes[0].primitives[0];
    EXPECT_EQ(prim.attributes.count("NORMAL"), 0u);
    EXPECT_EQ(e.model.accessors[static_cast<std::size_t>(prim.attributes.at("POSITION"))].count, 8u)
        << "each corner of the cube once";
    // Every triangle, counter-clockwise, faces away from the cube's centre (0.5 0.5 0.5): what a
    // viewer's flat normal will show.
    auto pos = read<float>(e.model, prim.attributes.at("POSITION"));
    auto idx = read<std::uint16_t>(e.model, prim.indices);
    ASSERT_EQ(idx.size(), 36u);
    for (std::size_t t = 0; t < 12; ++t) {
      double p[3][3];
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) p[k][c] = pos[3 * idx[3 * t + static_cast<std::size_t>(k)] + static_cast<std::size_t>(c)];
      double u[3], v[3], n[3], out = 0;
      for (int c = 0; c < 3; ++c) u[c] = p[1][c] - p[0][c], v[c] = p[2][c] - p[0][c];
      n[0] = u[1] * v[2] - u[2] * v[1], n[1] = u[2] * v[0] - u[0] * v[2], n[2] = u[0] * v[1] - u[1] * v[0];
      for (int c = 0; c < 3; ++c) out += n[c] * ((p[0][c] + p[1][c] + p[2][c]) / 3 - 0.5);
      EXPECT_GT(out, 0) << "triangle " << t << " faces inwards";
    }
  }
  // A quad bent out of its plane (corner 2 raised): its two triangles have their own normals.
  auto bent = convert("Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0.3, 0 1 0 ] }\n"
                      "coordIndex [ 0 1 2 3 ] } }\n");
  EXPECT_EQ(bent.model.meshes[0].primitives[0].attributes.count("NORMAL"), 1u);
  // Smooth shading across the cube's edges (creaseAngle 2 > 90 degrees): normals written.
  auto smooth = convert("Shape { geometry IndexedFaceSet { creaseAngle 2 " + cube + " } }\n");
  EXPECT_EQ(smooth.model.meshes[0].primitives[0].attributes.count("NORMAL"), 1u);
}

TEST(Gltf, VertexColoursAreLinear) {
  auto e = convert("Shape { geometry PointSet { coord Coordinate { point [ 0 0 0, 1 0 0 ] } color Color { color [ 0.5 0.25 0.04, 0 1 0.1 ] } } }\n");
  const auto& prim = e.model.meshes[0].primitives[0];
  auto col = read<float>(e.model, prim.attributes.at("COLOR_0"));
  // The hand values of Gltf.MaterialMapping and Gltf.LightsAndViewpoints.
  std::vector<double> want = {0.214041, 0.050876, 0.003096, 0, 1, 0.010023};
  ASSERT_EQ(col.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(col[i], want[i], 1e-6) << i;
}

// A float VEC3 accessor read densely, sparse substitutions applied (glTF 2.0 3.6.2.3).
std::vector<float> readVec3(const tinygltf::Model& m, int accessor) {
  const auto& a = m.accessors[static_cast<std::size_t>(accessor)];
  std::vector<float> out(a.count * 3, 0.0f);
  if (a.bufferView >= 0) out = read<float>(m, accessor);
  if (a.sparse.isSparse) {
    auto view = [&](int v, int offset) {
      const auto& bv = m.bufferViews[static_cast<std::size_t>(v)];
      return m.buffers[static_cast<std::size_t>(bv.buffer)].data.data() + bv.byteOffset + static_cast<std::size_t>(offset);
    };
    const unsigned char* idx = view(a.sparse.indices.bufferView, a.sparse.indices.byteOffset);
    const unsigned char* val = view(a.sparse.values.bufferView, a.sparse.values.byteOffset);
    for (int k = 0; k < a.sparse.count; ++k) {
      std::uint32_t i = 0;
      if (a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        std::uint16_t s16;
        std::memcpy(&s16, idx + 2 * k, 2);
        i = s16;
      } else if (a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
        i = idx[k];
      } else {
        std::memcpy(&i, idx + 4 * k, 4);
      }
      std::memcpy(&out[3 * i], val + 12 * k, 12);
    }
  }
  return out;
}

// A baked animation leaves out the deltas its tolerance cannot see (docs/gltf.md): a quad whose
// expression moves point 0 by 0.5, point 1 by 1e-5 and point 2 by 2e-4 (in its plane, so no
// normal changes), played up to weight 3. The face is the quad's diagonal, sqrt 2; the default
// tolerance 1e-4 of it, halved and divided by the peak weight, is 2.36e-5: point 1's delta goes,
// the others stay. With tolerance 0 every delta stays; without an animation too.
TEST(Gltf, BakedDeltasBelowTheToleranceAreLeftOut) {
  auto quad = [](const char* p0, const char* p1, const char* p2) {
    return std::string("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord DEF Q Coordinate { point [ ") + p0 +
           ", " + p1 + ", " + p2 + ", 0 1 0 ] } coordIndex [ 0 1 2 3 -1 ] } }\n";
  };
  auto canon = test::parse(quad("0 0 0", "1 0 0", "1 1 0"), {}, "canonical.wrl");
  auto moved = test::parse(quad("0.5 0 0", "1.00001 0 0", "1.0002 1 0"), {}, "e.wrl");
  DiagnosticSink sink;
  auto rig = FaceRig::extract(*canon.scene, {"e"}, {moved.scene.get()}, ExtractOptions{}, sink);
  ASSERT_TRUE(rig) << sink.formatAll();
  anim::WeightTimeline tl;
  tl.names = {"e"};
  tl.fps = 10;
  tl.frames = 31;
  for (std::size_t f = 0; f < tl.frames; ++f) tl.weights.push_back(static_cast<float>(f) / 10.0f);  // 0 .. 3
  auto kept = [&](const anim::WeightTimeline* timeline, double tolerance) {
    GltfOptions opts;
    opts.tolerance.position = tolerance;
    std::string bytes;
    GltfReport report;
    DiagnosticSink s;
    EXPECT_TRUE(rigToGltf(*rig, timeline, opts, bytes, &report, s)) << s.formatAll();
    const tinygltf::Model model = loadGlb(bytes);
    const auto d = readVec3(model, model.meshes[0].primitives[0].targets.at(0).at("POSITION"));
    std::vector<std::size_t> nonzero;
    for (std::size_t v = 0; v < d.size() / 3; ++v)
      if (d[3 * v] != 0 || d[3 * v + 1] != 0 || d[3 * v + 2] != 0) nonzero.push_back(v);
    return std::make_pair(nonzero.size(), report.dropped_deltas);
  };
  EXPECT_EQ(kept(&tl, 1e-4), std::make_pair(std::size_t{2}, std::size_t{1}));
  EXPECT_EQ(kept(&tl, 0), std::make_pair(std::size_t{3}, std::size_t{0}));
  EXPECT_EQ(kept(nullptr, 1e-4), std::make_pair(std::size_t{3}, std::size_t{0}));
}

TEST(Gltf, RigNormalsAreTheStaticNormalsAndUnmovedVerticesHaveZeroDeltas) {
  // A smooth 5 x 5 grid in z = 0 (creaseAngle 3); the expression raises the centre point (2, 2).
  auto grid = [](float lift) {
    std::string pts, idx;
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i)
        pts += std::to_string(i) + " " + std::to_string(j) + " " + ((i == 2 && j == 2) ? std::to_string(lift) : "0") + ", ";
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        int a = j * 5 + i;
        idx += std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + 6) + " " + std::to_string(a + 5) + " -1 ";
      }
    return "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { creaseAngle 3 coord DEF G Coordinate { point [ " + pts +
           " ] } coordIndex [ " + idx + " ] } }\n";
  };
  auto canon = test::parse(grid(0), {}, "canonical.wrl");
  auto up = test::parse(grid(0.5f), {}, "up.wrl");
  DiagnosticSink sink;
  auto rig = FaceRig::extract(*canon.scene, {"up"}, {up.scene.get()}, ExtractOptions{}, sink);
  ASSERT_TRUE(rig) << sink.formatAll();
  std::string bytes;
  GltfReport report;
  ASSERT_TRUE(rigToGltf(*rig, nullptr, GltfOptions{}, bytes, &report, sink)) << sink.formatAll();
  const tinygltf::Model model = loadGlb(bytes);
  ASSERT_FALSE(model.meshes.empty());
  auto flat = convert(grid(0));
  const auto& prim = model.meshes[0].primitives[0];
  // The base NORMAL of the rig's export is the static conversion's, bit for bit (one computation).
  EXPECT_EQ(readVec3(model, prim.attributes.at("NORMAL")), readVec3(flat.model, flat.model.meshes[0].primitives[0].attributes.at("NORMAL")));
  ASSERT_EQ(prim.targets.size(), 1u);
  const auto pos = readVec3(model, prim.attributes.at("POSITION"));
  const auto base = readVec3(model, prim.attributes.at("NORMAL"));
  const auto dn = readVec3(model, prim.targets[0].at("NORMAL"));
  std::size_t moved = 0;
  for (std::size_t v = 0; v < pos.size() / 3; ++v) {
    const float x = pos[3 * v], y = pos[3 * v + 1];
    // Only the faces around (2, 2) tilt: points at least two steps away keep their normal exactly.
    if (std::fabs(x - 2) >= 2 || std::fabs(y - 2) >= 2) {
      EXPECT_EQ(dn[3 * v], 0.0f);
      EXPECT_EQ(dn[3 * v + 1], 0.0f);
      EXPECT_EQ(dn[3 * v + 2], 0.0f);
      continue;
    }
    Vec3 n(base[3 * v] + dn[3 * v], base[3 * v + 1] + dn[3 * v + 1], base[3 * v + 2] + dn[3 * v + 2]);
    EXPECT_NEAR(length(n), 1.0f, 1e-5f);
    // A point beside the raised centre leans away from it; the centre stays upright by symmetry.
    if (x > 2.5f) {
      EXPECT_GT(n.x, 0.05f);
    }
    if (x < 1.5f) {
      EXPECT_LT(n.x, -0.05f);
    }
    if (std::fabs(x - 2) < 0.5f && std::fabs(y - 2) < 0.5f) {
      EXPECT_NEAR(n.z, 1.0f, 1e-6f);
    }
    moved += std::fabs(dn[3 * v]) + std::fabs(dn[3 * v + 1]) > 0;
  }
  EXPECT_EQ(moved, 8u);  // the eight neighbours of the centre
}

TEST(Gltf, LightsAndViewpoints) {
  auto e = convert("DEF Sun DirectionalLight { direction 0 -1 0 color 1 0.5 0.04 }\nViewpoint { position 0 1 5 fieldOfView 0.6 }\n");
  ASSERT_EQ(e.model.lights.size(), 1u);
  EXPECT_EQ(e.model.lights[0].type, "directional");
  // Linear light colour: 1 -> 1, 0.5 -> 0.214041, and 0.04 on the straight part: 0.04 / 12.92.
  ASSERT_EQ(e.model.lights[0].color.size(), 3u);
  EXPECT_NEAR(e.model.lights[0].color[0], 1.0, 1e-7);
  EXPECT_NEAR(e.model.lights[0].color[1], 0.214041, 1e-6);
  EXPECT_NEAR(e.model.lights[0].color[2], 0.003096, 1e-6);
  ASSERT_EQ(e.model.cameras.size(), 1u);
  EXPECT_NEAR(e.model.cameras[0].perspective.yfov, 0.6, 1e-7);
  // The light's node turns -Z onto (0,-1,0).
  for (const auto& n : e.model.nodes)
    if (n.name == "Sun") {
      Vec3 d = applyNode(n, {0, 0, -1});
      EXPECT_NEAR(d.y, -1, 1e-5);
    }
}


// The JSON is written by the exporter itself (json_out.cpp): strings that need escapes and
// numbers that need every digit read back exactly, in a .glb and in a .gltf.
TEST(Gltf, JsonTextAndNumbersReadBackExactly) {
  const std::string vrml =
      "WorldInfo { title \"say \\\"hi\\\" \\\\ back\tslash\" info [ \"line one\nline two\" ] }\n"
      "DEF Moved Transform { translation 0.1 -1e-7 123456.7 rotation 0 0 1 0.3\n"
      "  children Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } coordIndex [0 1 2] } } }\n";
  GltfOptions text;
  text.binary = false;
  for (bool binary : {true, false}) {
    tinygltf::Model model;
    if (binary) {
      model = convert(vrml).model;
    } else {
      auto p = test::parse("#VRML V2.0 utf8\n" + vrml);
      std::string bytes;
      DiagnosticSink sink;
      ASSERT_TRUE(sceneToGltf(*p.scene, text, bytes, nullptr, sink)) << sink.formatAll();
      tinygltf::TinyGLTF io;
      std::string err, warn;
      ASSERT_TRUE(io.LoadASCIIFromString(&model, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()), ""))
          << err;
      ASSERT_EQ(model.buffers.size(), 1u);
      EXPECT_GT(model.buffers[0].data.size(), 0u) << "the .gltf carries its buffer as a data URI";
    }
    SCOPED_TRACE(binary ? ".glb" : ".gltf");
    ASSERT_TRUE(model.asset.extras.IsObject());
    EXPECT_EQ(model.asset.extras.Get("title").Get<std::string>(), "say \"hi\" \\ back\tslash");
    ASSERT_TRUE(model.asset.extras.Get("info").IsArray());
    EXPECT_EQ(model.asset.extras.Get("info").Get(0).Get<std::string>(), "line one\nline two");
    const tinygltf::Node* moved = nullptr;
    for (const auto& n : model.nodes)
      if (n.name == "Moved") moved = &n;
    ASSERT_NE(moved, nullptr);
    ASSERT_EQ(moved->translation.size(), 3u);
    // The file's numbers are single precision (clause 5.4, SFFloat); each must come back as the
    // very double the float is, not a rounding of it.
    EXPECT_EQ(moved->translation[0], static_cast<double>(0.1f));
    EXPECT_EQ(moved->translation[1], static_cast<double>(-1e-7f));
    EXPECT_EQ(moved->translation[2], static_cast<double>(123456.7f));
    ASSERT_EQ(moved->rotation.size(), 4u);
    EXPECT_NEAR(moved->rotation[2], std::sin(0.15), 1e-7);
    EXPECT_NEAR(moved->rotation[3], std::cos(0.15), 1e-7);
  }
}
// The .glb in pieces (GltfBytes) read by hand as the GLB layout of glTF 2.0 section 4.4: a
// 12-byte header ("glTF", version 2, the whole length), a JSON chunk padded with spaces to 4
// bytes, a BIN chunk padded with zeros; written by writeFile from its pieces, the file is those
// bytes, and tinygltf loads it.
TEST(Gltf, GlbPiecesFollowTheBinaryLayout) {
  auto p = test::parse(
      "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } coordIndex [0 1 2] } }\n");
  GltfBytes glb;
  DiagnosticSink sink;
  ASSERT_TRUE(sceneToGltf(*p.scene, GltfOptions{}, glb, nullptr, sink)) << sink.formatAll();
  const std::vector<std::string_view> pieces = glb.pieces();
  std::string all;
  for (std::string_view piece : pieces) all += piece;
  ASSERT_EQ(all.size(), glb.size());
  ASSERT_GE(all.size(), 28u);
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, all.data() + at, 4);
    return v;
  };
  EXPECT_EQ(all.substr(0, 4), "glTF");
  EXPECT_EQ(u32(4), 2u);
  EXPECT_EQ(u32(8), all.size());
  const std::uint32_t json_len = u32(12);
  EXPECT_EQ(json_len % 4, 0u);
  EXPECT_EQ(all.substr(16, 4), "JSON");
  const std::string json = all.substr(20, json_len);
  EXPECT_FALSE(nlohmann::json::parse(json, nullptr, false).is_discarded());
  const std::size_t bin_at = 20 + json_len;
  ASSERT_LE(bin_at + 8, all.size());
  const std::uint32_t bin_len = u32(bin_at);
  EXPECT_EQ(bin_len % 4, 0u);
  EXPECT_EQ(all.substr(bin_at + 4, 4), std::string("BIN\0", 4));
  EXPECT_EQ(bin_at + 8 + bin_len, all.size());
  // The binary chunk holds the buffer the JSON declares, then zeros.
  const std::size_t declared = nlohmann::json::parse(json)["buffers"][0]["byteLength"].get<std::size_t>();
  ASSERT_LE(declared, bin_len);
  EXPECT_LT(bin_len - declared, 4u);
  for (std::size_t i = bin_at + 8 + declared; i < all.size(); ++i) EXPECT_EQ(all[i], '\0') << "padding byte " << i;
  EXPECT_EQ(glb.joined(), all);
  // Three points of 12 bytes and 3 two-byte indices: 42 bytes, so the chunk is padded.
  EXPECT_EQ(declared, 42u);
  EXPECT_EQ(pieces.size(), 3u);
  const std::string path = test::tempDir("glb-pieces") + "/pieces.glb";
  ASSERT_TRUE(writeFile(path, pieces).ok());
  Result<std::string> back = readFile(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, all);
  tinygltf::Model model;
  tinygltf::TinyGLTF io;
  std::string err, warn;
  EXPECT_TRUE(io.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(all.data()),
                                      static_cast<unsigned>(all.size()), ""))
      << err;
}

// ---------------------------------------------------------------- VRML animation in (clause 6.50, 4.6.8)

const tinygltf::AnimationChannel& channelFor(const tinygltf::Animation& a, const std::string& path) {
  for (const auto& c : a.channels)
    if (c.target_path == path) return c;
  ADD_FAILURE() << "no " << path << " channel";
  static tinygltf::AnimationChannel none;
  return none;
}

TEST(GltfVrmlAnimation, PositionOrientationKeysScaledByTheCycle) {
  auto e = convert(
      "DEF Box Transform { children Shape { geometry Box {} } }\n"
      "DEF Clock TimeSensor { cycleInterval 2 loop TRUE }\n"
      "DEF Move PositionInterpolator { key [ 0 0.5 1 ] keyValue [ 0 0 0, 1 0 0, 1 2 0 ] }\n"
      "DEF Turn OrientationInterpolator { key [ 0 1 ] keyValue [ 0 1 0 0, 0 1 0 1.5707963 ] }\n"
      "ROUTE Clock.fraction_changed TO Move.set_fraction\n"
      "ROUTE Clock.fraction_changed TO Turn.set_fraction\n"
      "ROUTE Move.value_changed TO Box.set_translation\n"
      "ROUTE Turn.value_changed TO Box.set_rotation\n");
  ASSERT_EQ(e.model.animations.size(), 1u);
  const auto& a = e.model.animations[0];
  EXPECT_EQ(a.name, "Clock");
  EXPECT_TRUE(a.extras.Get("loop").Get<bool>());
  EXPECT_EQ(a.extras.Get("cycleInterval").GetNumberAsDouble(), 2.0);
  const auto& t = channelFor(a, "translation");
  const auto& ts = a.samplers[static_cast<std::size_t>(t.sampler)];
  EXPECT_EQ(ts.interpolation, "LINEAR");
  // Key fractions times cycleInterval 2 s: 0, 1, 2 seconds.
  EXPECT_EQ(read<float>(e.model, ts.input), (std::vector<float>{0, 1, 2}));
  EXPECT_EQ(read<float>(e.model, ts.output), (std::vector<float>{0, 0, 0, 1, 0, 0, 1, 2, 0}));
  EXPECT_EQ(e.model.nodes[static_cast<std::size_t>(t.target_node)].name, "Box");
  // The two channels share the union of the keys (0, 1, 2 s). 90 degrees about Y at 2 s, 45 at
  // 1 s: quaternion (x, y, z, w) = (0, sin(angle / 2), 0, cos(angle / 2)).
  const auto& r = channelFor(a, "rotation");
  auto q = read<float>(e.model, a.samplers[static_cast<std::size_t>(r.sampler)].output);
  ASSERT_EQ(q.size(), 12u);
  const double pi = 3.14159265358979;
  for (std::size_t k = 0; k < 3; ++k) {
    double half = 0.25 * pi * 0.5 * static_cast<double>(k);
    EXPECT_NEAR(q[4 * k], 0, 1e-6);
    EXPECT_NEAR(q[4 * k + 1], std::sin(half), 1e-6) << k;
    EXPECT_NEAR(q[4 * k + 2], 0, 1e-6);
    EXPECT_NEAR(q[4 * k + 3], std::cos(half), 1e-6) << k;
  }
  EXPECT_EQ(e.sink.formatAll().find("not carried"), std::string::npos) << e.sink.formatAll();
}

TEST(GltfVrmlAnimation, CoordinateInterpolatorIsOneMorphTargetPerKey) {
  auto e = convert(
      "Shape { geometry IndexedFaceSet { coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }\n"
      "DEF Clock TimeSensor { cycleInterval 4 }\n"
      "DEF Wave CoordinateInterpolator { key [ 0 0.25 1 ]\n"
      "  keyValue [ 0 0 0, 1 0 0, 0 1 0,  0 0 1, 1 0 0, 0 1 0,  0 0 0, 2 0 0, 0 1 0 ] }\n"
      "ROUTE Clock.fraction_changed TO Wave.set_fraction\n"
      "ROUTE Wave.value_changed TO C.set_point\n");
  ASSERT_EQ(e.model.meshes.size(), 1u);
  const auto& prim = e.model.meshes[0].primitives[0];
  ASSERT_EQ(prim.targets.size(), 3u);
  // Each target is its key's points minus the Coordinate's own (vertex v is coordinate v here).
  auto d1 = read<float>(e.model, prim.targets[1].at("POSITION"));
  auto d2 = read<float>(e.model, prim.targets[2].at("POSITION"));
  EXPECT_EQ(d1, (std::vector<float>{0, 0, 1, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(d2, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 0, 0}));
  ASSERT_EQ(e.model.animations.size(), 1u);
  const auto& a = e.model.animations[0];
  EXPECT_FALSE(a.extras.Get("loop").Get<bool>());
  const auto& w = channelFor(a, "weights");
  const auto& s = a.samplers[static_cast<std::size_t>(w.sampler)];
  EXPECT_EQ(read<float>(e.model, s.input), (std::vector<float>{0, 1, 4}));
  // One-hot at the keys: the weights are exact there and linear between, as the VRML is.
  EXPECT_EQ(read<float>(e.model, s.output), (std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
}

// A CoordinateInterpolator played at a pace (TimeSensor -> ScalarInterpolator -> its set_fraction,
// clause 4.10.3; a baked mesh's pace): the weights at the pace's keys and where its value crosses
// one of the shapes' keys. By hand, cycle 3 s: the pace is 0, 0.25, 1 at fractions 0, 0.5, 1; it
// crosses the shapes' key 0.5 at 0.5 + (0.5 - 0.25) / 0.75 * 0.5 = 2/3 (2 s); at 1.5 s it is 0.25,
// half way from shape 0 to shape 1.
TEST(GltfVrmlAnimation, APacedCoordinateInterpolatorPlaysThroughItsPace) {
  auto e = convert(
      "Shape { geometry IndexedFaceSet { coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }\n"
      "DEF Clock TimeSensor { cycleInterval 3 }\n"
      "DEF Pace ScalarInterpolator { key [ 0 0.5 1 ] keyValue [ 0 0.25 1 ] }\n"
      "DEF Wave CoordinateInterpolator { key [ 0 0.5 1 ]\n"
      "  keyValue [ 0 0 0, 1 0 0, 0 1 0,  0 0 1, 1 0 0, 0 1 0,  0 0 0, 2 0 0, 0 1 0 ] }\n"
      "ROUTE Clock.fraction_changed TO Pace.set_fraction\n"
      "ROUTE Pace.value_changed TO Wave.set_fraction\n"
      "ROUTE Wave.value_changed TO C.set_point\n");
  EXPECT_EQ(e.sink.formatAll(), "");
  ASSERT_EQ(e.model.meshes.size(), 1u);
  ASSERT_EQ(e.model.meshes[0].primitives[0].targets.size(), 3u);
  ASSERT_EQ(e.model.animations.size(), 1u);
  const auto& a = e.model.animations[0];
  const auto& w = channelFor(a, "weights");
  const auto& s = a.samplers[static_cast<std::size_t>(w.sampler)];
  auto times = read<float>(e.model, s.input);
  ASSERT_EQ(times.size(), 4u);
  EXPECT_FLOAT_EQ(times[0], 0);
  EXPECT_FLOAT_EQ(times[1], 1.5f);
  EXPECT_FLOAT_EQ(times[2], 2);
  EXPECT_FLOAT_EQ(times[3], 3);
  auto v = read<float>(e.model, s.output);
  const std::vector<float> want = {1, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1};
  ASSERT_EQ(v.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(v[i], want[i], 1e-6) << i;
}

// A TimeSensor started by a ProximitySensor enclosing the world (clause 6.38: enterTime at load)
// runs from load, as a glTF clip does: nothing to warn about. A small box is a real event.
TEST(GltfVrmlAnimation, AWorldProximitySensorStartsAtLoad) {
  auto scene = [](const std::string& size) {
    return "DEF Start ProximitySensor { size " + size + " }\n"
           "DEF Clock TimeSensor { cycleInterval 1 loop TRUE stopTime 1 }\n"
           "DEF Move PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 1 0 0 ] }\n"
           "DEF T Transform { children Shape { geometry Box {} } }\n"
           "ROUTE Start.enterTime TO Clock.set_startTime\n"
           "ROUTE Clock.fraction_changed TO Move.set_fraction\n"
           "ROUTE Move.value_changed TO T.set_translation\n";
  };
  auto world = convert(scene("1e9 1e9 1e9"));
  EXPECT_EQ(world.sink.formatAll(), "");
  EXPECT_EQ(world.model.animations.size(), 1u);
  auto room = convert(scene("2 2 2"));
  EXPECT_THAT(room.sink.formatAll(), ::testing::HasSubstr("TimeSensor 'Clock' is started by an event"));
  EXPECT_THAT(room.sink.formatAll(), ::testing::HasSubstr("ProximitySensor 'Start' is not carried"));
}

// TimeSensors that all run from load play together in a VRML browser: one glTF animation over
// the least common multiple of their cycles (2 s), the 1 s loop repeated; a sensor started by a
// click stays a clip of its own.
TEST(GltfVrmlAnimation, SensorsRunningFromLoadAreOneClip) {
  auto e = convert(
      "DEF A Transform { children Shape { geometry Box {} } }\n"
      "DEF B Transform { children Shape { geometry Box {} } }\n"
      "DEF C Transform { children [ DEF Touch TouchSensor {} Shape { geometry Box {} } ] }\n"
      "DEF Fast TimeSensor { cycleInterval 1 loop TRUE }\n"
      "DEF Slow TimeSensor { cycleInterval 2 loop TRUE }\n"
      "DEF Click TimeSensor { cycleInterval 3 }\n"
      "DEF MoveA PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 1 0 0 ] }\n"
      "DEF MoveB PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 0 1 0 ] }\n"
      "DEF MoveC PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 0 0 1 ] }\n"
      "ROUTE Fast.fraction_changed TO MoveA.set_fraction\nROUTE MoveA.value_changed TO A.set_translation\n"
      "ROUTE Slow.fraction_changed TO MoveB.set_fraction\nROUTE MoveB.value_changed TO B.set_translation\n"
      "ROUTE Touch.touchTime TO Click.set_startTime\n"
      "ROUTE Click.fraction_changed TO MoveC.set_fraction\nROUTE MoveC.value_changed TO C.set_translation\n");
  ASSERT_EQ(e.model.animations.size(), 2u);
  const auto& both = e.model.animations[0];
  EXPECT_EQ(both.name, "Fast+Slow");
  ASSERT_EQ(both.channels.size(), 2u);
  // Fast: 0 -> 1 in each second, twice; the second cycle's first key just after 1 s.
  int fast_channel = -1;
  for (std::size_t c = 0; c < both.channels.size(); ++c)
    if (e.model.nodes[static_cast<std::size_t>(both.channels[c].target_node)].name == "A") fast_channel = static_cast<int>(c);
  ASSERT_GE(fast_channel, 0);
  const auto& fast = both.samplers[static_cast<std::size_t>(both.channels[static_cast<std::size_t>(fast_channel)].sampler)];
  auto t = read<float>(e.model, fast.input);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0], 0.0f);
  EXPECT_EQ(t[1], 1.0f);
  EXPECT_GT(t[2], 1.0f);
  EXPECT_NEAR(t[2], 1.0f, 1e-6);
  EXPECT_EQ(t[3], 2.0f);
  auto v = read<float>(e.model, fast.output);
  EXPECT_EQ(v, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0}));
  EXPECT_EQ(e.model.animations[1].name, "Click");
}

TEST(Gltf, MaterialsAreSharedByValue) {
  // Four shapes, each with its own Appearance: A and B have equal Material fields (B written in
  // full, A by its defaults plus the same colour), C differs in its colour, D has A's Material
  // but is solid FALSE (double-sided in glTF, so not the same material); E is A's colour again
  // but animated, and keeps its own. By hand: materials {A=B}, {C}, {D}, {E}: 4, and the glTF
  // material of the animation channel is E's. (Boxes of different sizes, so that each shape keeps
  // its own mesh.)
  auto e = convert(
      "Shape { appearance Appearance { material Material { diffuseColor 0.2 0.4 0.6 } } geometry Box {} }\n"
      "Shape { appearance Appearance { material Material { diffuseColor 0.2 0.4 0.6 ambientIntensity 0.2 "
      "shininess 0.2 transparency 0 } } geometry Box { size 1 1 1 } }\n"
      "Shape { appearance Appearance { material Material { diffuseColor 0.2 0.4 0.7 } } geometry Box { size 3 3 3 } }\n"
      "Shape { appearance Appearance { material Material { diffuseColor 0.2 0.4 0.6 } } "
      "geometry IndexedFaceSet { solid FALSE coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }\n"
      "Shape { appearance Appearance { material DEF E Material { diffuseColor 0.2 0.4 0.6 } } geometry Box { size 4 4 4 } }\n"
      "DEF Clock TimeSensor { cycleInterval 1 loop TRUE }\n"
      "DEF Fade ColorInterpolator { key [ 0 1 ] keyValue [ 0.2 0.4 0.6, 0 0 1 ] }\n"
      "ROUTE Clock.fraction_changed TO Fade.set_fraction\n"
      "ROUTE Fade.value_changed TO E.set_diffuseColor\n");
  ASSERT_EQ(e.model.materials.size(), 4u);
  EXPECT_EQ(e.report.materials, 4u);
  ASSERT_EQ(e.model.meshes.size(), 5u);
  auto material = [&](std::size_t mesh) { return e.model.meshes[mesh].primitives[0].material; };
  EXPECT_EQ(material(0), material(1));
  EXPECT_NE(material(0), material(2));
  EXPECT_NE(material(0), material(3));
  EXPECT_TRUE(e.model.materials[static_cast<std::size_t>(material(3))].doubleSided);
  EXPECT_FALSE(e.model.materials[static_cast<std::size_t>(material(0))].doubleSided);
  EXPECT_NE(material(4), material(0));
  std::uint32_t len = 0;
  std::memcpy(&len, e.bytes.data() + 12, 4);
  auto j = nlohmann::json::parse(e.bytes.substr(20, len));
  EXPECT_EQ(j["animations"][0]["channels"][0]["target"]["extensions"]["KHR_animation_pointer"]["pointer"],
            "/materials/" + std::to_string(material(4)) + "/pbrMetallicRoughness/baseColorFactor");
}

TEST(Gltf, EqualMeshesAreShared) {
  // Three copies of one triangle in different Transforms (written out, not USEd), a fourth with
  // one point moved, a fifth equal to the first but red, and a sixth equal but moved by a
  // CoordinateInterpolator. By hand: meshes {1,2,3}, {4}, {5}, {6}: 4 meshes, 6 mesh nodes.
  std::string tri = "coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ]";
  std::string grey = "appearance Appearance { material Material {} }";
  auto e = convert("Transform { children Shape { " + grey + " geometry IndexedFaceSet { " + tri + " } } }\n" +
                   "Transform { translation 2 0 0 children Shape { " + grey + " geometry IndexedFaceSet { " + tri + " } } }\n" +
                   "Transform { translation 4 0 0 children Shape { " + grey + " geometry IndexedFaceSet { " + tri + " } } }\n" +
                   "Shape { " + grey + " geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 2 0 ] } coordIndex [ 0 1 2 ] } }\n" +
                   "Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } } geometry IndexedFaceSet { " + tri + " } }\n" +
                   "Shape { " + grey + " geometry IndexedFaceSet { coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }\n" +
                   "DEF Clock TimeSensor { cycleInterval 1 loop TRUE }\n"
                   "DEF Move CoordinateInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 1 0 0, 0 1 0, 0 0 1, 1 0 1, 0 1 1 ] }\n"
                   "ROUTE Clock.fraction_changed TO Move.set_fraction\n"
                   "ROUTE Move.value_changed TO C.set_point\n");
  EXPECT_EQ(e.model.meshes.size(), 4u);
  EXPECT_EQ(e.report.shared_meshes, 2u);
  std::vector<int> mesh_of_node;
  for (const auto& n : e.model.nodes)
    if (n.mesh >= 0) mesh_of_node.push_back(n.mesh);
  ASSERT_EQ(mesh_of_node.size(), 6u);
  EXPECT_EQ(mesh_of_node[0], mesh_of_node[1]);
  EXPECT_EQ(mesh_of_node[0], mesh_of_node[2]);
  std::set<int> distinct(mesh_of_node.begin() + 2, mesh_of_node.end());
  EXPECT_EQ(distinct.size(), 4u);
  // The morph-animated copy keeps its own mesh, with its targets.
  EXPECT_FALSE(e.model.meshes[static_cast<std::size_t>(mesh_of_node[5])].primitives[0].targets.empty());
}

TEST(GltfVrmlAnimation, MaterialColourThroughAnimationPointer) {
  auto e = convert(
      "Shape { appearance Appearance { material DEF M Material { diffuseColor 1 0 0 } } geometry Sphere {} }\n"
      "DEF Clock TimeSensor { cycleInterval 1 loop TRUE }\n"
      "DEF Fade ColorInterpolator { key [ 0 1 ] keyValue [ 1 0 0, 0 0 1 ] }\n"
      "ROUTE Clock.fraction_changed TO Fade.set_fraction\n"
      "ROUTE Fade.value_changed TO M.set_diffuseColor\n");
  // tinygltf does not read pointer channels: read the GLB's JSON chunk (after the 12-byte header
  // and the 8-byte chunk header) with a second JSON reader.
  ASSERT_GT(e.bytes.size(), 20u);
  std::uint32_t len = 0;
  std::memcpy(&len, e.bytes.data() + 12, 4);
  auto j = nlohmann::json::parse(e.bytes.substr(20, len));
  ASSERT_EQ(j["animations"].size(), 1u);
  const auto& c = j["animations"][0]["channels"][0];
  EXPECT_EQ(c["target"]["path"], "pointer");
  EXPECT_EQ(c["target"]["extensions"]["KHR_animation_pointer"]["pointer"], "/materials/0/pbrMetallicRoughness/baseColorFactor");
  // RGB and alpha = 1 - transparency (0), at 0 s and 1 s.
  int sampler = c["sampler"];
  int out = j["animations"][0]["samplers"][sampler]["output"];
  int in = j["animations"][0]["samplers"][sampler]["input"];
  EXPECT_EQ(read<float>(e.model, out), (std::vector<float>{1, 0, 0, 1, 0, 0, 1, 1}));
  EXPECT_EQ(read<float>(e.model, in), (std::vector<float>{0, 1}));
  EXPECT_THAT(j["extensionsUsed"].get<std::vector<std::string>>(), ::testing::Contains("KHR_animation_pointer"));
}

TEST(GltfVrmlAnimation, WhatCannotBeMappedIsReportedWithItsPosition) {
  auto e = convert(
      "DEF T Transform { children [ DEF Touch TouchSensor {} Shape { geometry Box {} } ] }\n"
      "DEF Clock TimeSensor { cycleInterval 1 }\n"
      "DEF Move PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 1 0 0 ] }\n"
      "DEF S Script { eventOut SFFloat f url \"javascript: function initialize() { f = 0.5; }\" }\n"
      "DEF Lift PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 0 1 0 ] }\n"
      "ROUTE Touch.touchTime TO Clock.set_startTime\n"
      "ROUTE Clock.fraction_changed TO Move.set_fraction\n"
      "ROUTE Move.value_changed TO T.set_translation\n"
      "ROUTE S.f TO Lift.set_fraction\n"
      "ROUTE Lift.value_changed TO T.set_scale\n");
  std::string all = e.sink.formatAll();
  EXPECT_THAT(all, ::testing::HasSubstr("test.wrl:3:11: warning: TimeSensor 'Clock' is started by an event"));
  EXPECT_THAT(all, ::testing::HasSubstr("test.wrl:6:10: warning: PositionInterpolator 'Lift' is driven by something "
                                        "other than a TimeSensor"));
  // The rest still converts: the clip of Clock moves T.
  ASSERT_EQ(e.model.animations.size(), 1u);
  EXPECT_EQ(channelFor(e.model.animations[0], "translation").target_path, "translation");
}

TEST(GltfVrmlAnimation, ScaleOrientationTracksAreReportedNotBent) {
  auto e = convert(
      "DEF T Transform { scale 2 1 1 scaleOrientation 0 0 1 0.5 children Shape { geometry Box {} } }\n"
      "DEF Clock TimeSensor { cycleInterval 1 loop TRUE }\n"
      "DEF Spin OrientationInterpolator { key [ 0 1 ] keyValue [ 0 0 1 0, 0 0 1 1 ] }\n"
      "DEF Twist OrientationInterpolator { key [ 0 1 ] keyValue [ 0 0 1 0.5, 0 0 1 1 ] }\n"
      "ROUTE Clock.fraction_changed TO Spin.set_fraction\n"
      "ROUTE Clock.fraction_changed TO Twist.set_fraction\n"
      "ROUTE Spin.value_changed TO T.set_rotation\n"
      "ROUTE Twist.value_changed TO T.set_scaleOrientation\n");
  EXPECT_THAT(e.sink.formatAll(), ::testing::HasSubstr("test.wrl:5:11: warning: OrientationInterpolator 'Twist' animates the "
                                                       "scaleOrientation of a Transform with a scaleOrientation"));
  // The rotation still plays: at 1 s the outer node turns by rotation x scaleOrientation =
  // 1 + 0.5 rad about Z (the scaleOrientation held at its own value).
  ASSERT_EQ(e.model.animations.size(), 1u);
  const auto& a = e.model.animations[0];
  const auto& r = channelFor(a, "rotation");
  auto q = read<float>(e.model, a.samplers[static_cast<std::size_t>(r.sampler)].output);
  ASSERT_EQ(q.size(), 8u);
  EXPECT_NEAR(q[6], std::sin(0.75), 1e-6);
  EXPECT_NEAR(q[7], std::cos(0.75), 1e-6);
}

}  // namespace
}  // namespace iface
