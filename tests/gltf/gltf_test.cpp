// The glTF exporter read back with tinygltf (a second reader), values checked by hand.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <tiny_gltf.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "exporters/gltf/gltf.h"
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

Exported convert(const std::string& vrml, GltfOptions opts = {}) {
  Exported e;
  auto p = test::parse("#VRML V2.0 utf8\n" + vrml);
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  EXPECT_TRUE(sceneToGltf(*p.scene, opts, e.bytes, &e.report, e.sink)) << e.sink.formatAll();
  tinygltf::TinyGLTF io;
  std::string err, warn;
  EXPECT_TRUE(io.LoadBinaryFromMemory(&e.model, &err, &warn, reinterpret_cast<const unsigned char*>(e.bytes.data()),
                                      static_cast<unsigned>(e.bytes.size())))
      << err;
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
  EXPECT_EQ(m.pbrMetallicRoughness.baseColorFactor, (std::vector<double>{0.5, 0.25, 1, 0.75}));
  EXPECT_EQ(m.alphaMode, "BLEND");
  EXPECT_EQ(m.pbrMetallicRoughness.metallicFactor, 0.0);
  // shininess 0.2: n = 25.6, roughness = sqrt(sqrt(2 / 27.6)) = 0.518838...
  EXPECT_NEAR(m.pbrMetallicRoughness.roughnessFactor, 0.518838, 1e-5);
  EXPECT_NEAR(m.emissiveFactor[0], 0.1, 1e-7);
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
  // A cube with creaseAngle 0: 24 vertices; per-face colours.
  auto e = convert("Shape { geometry IndexedFaceSet { colorPerVertex FALSE color Color { color [ 1 0 0, 0 1 0, 0 0 1, 1 1 0, 0 1 1, 1 0 1 ] }\n"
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

TEST(Gltf, LightsAndViewpoints) {
  auto e = convert("DEF Sun DirectionalLight { direction 0 -1 0 color 1 0.5 0 }\nViewpoint { position 0 1 5 fieldOfView 0.6 }\n");
  ASSERT_EQ(e.model.lights.size(), 1u);
  EXPECT_EQ(e.model.lights[0].type, "directional");
  ASSERT_EQ(e.model.cameras.size(), 1u);
  EXPECT_NEAR(e.model.cameras[0].perspective.yfov, 0.6, 1e-7);
  // The light's node turns -Z onto (0,-1,0).
  for (const auto& n : e.model.nodes)
    if (n.name == "Sun") {
      Vec3 d = applyNode(n, {0, 0, -1});
      EXPECT_NEAR(d.y, -1, 1e-5);
    }
}

}  // namespace
}  // namespace iface
