// VRML97 scenes to glTF 2.0: nodes, meshes, materials, textures, lights and cameras.
// The mapping rules are in docs/gltf.md.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "exporters/gltf/builder.h"
#include "iface/base/file_io.h"
#include "iface/base/version.h"
#include "iface/base/text.h"
#include "iface/geom/flatten.h"
#include "iface/render/image.h"
#include "iface/scene/expand.h"
#include "iface/scene/resources.h"
#include "iface/scene/field_values.h"

namespace iface::gltf_detail {

namespace fs = std::filesystem;

namespace {

std::vector<double> dvec(const Vec3& v) { return {v.x, v.y, v.z}; }
std::vector<double> dquat(const Quat& q0) {
  Quat q = q0.normalized();
  return {q.x, q.y, q.z, q.w};  // glTF order: x, y, z, w
}
bool isIdentity(const Quat& q) { return std::fabs(std::fabs(q.w) - 1.0) < 1e-12; }

// A node's glTF name: its DEF name, else its VRML type (also keeps tinygltf from writing an
// empty node as null).
std::string nodeName(const Node* n) { return n->def_name.empty() ? n->type->name : n->def_name; }

}  // namespace

// ---------------------------------------------------------------- buffers

int Builder::addView(const void* data, std::size_t bytes, int target, std::size_t stride) {
  while (bin.size() % 4) bin.push_back(0);  // glTF: accessor data 4-byte aligned
  const int view = addViewRecord(0, bin.size(), bytes, target, stride);
  bin.append(data, bytes);
  return view;
}

int Builder::addViewRecord(int buffer, std::size_t offset, std::size_t bytes, int target, std::size_t stride) {
  tinygltf::BufferView v;
  v.buffer = buffer;
  v.byteOffset = offset;
  v.byteLength = bytes;
  v.target = target;
  v.byteStride = stride;
  model.bufferViews.push_back(std::move(v));
  return static_cast<int>(model.bufferViews.size() - 1);
}

int Builder::addAccessor(int view, int component_type, std::size_t count, int type, std::vector<double> min,
                         std::vector<double> max, bool normalized) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component_type;
  a.count = count;
  a.type = type;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  a.normalized = normalized;
  model.accessors.push_back(std::move(a));
  return static_cast<int>(model.accessors.size() - 1);
}

int Builder::vec3Accessor(const std::vector<Vec3>& v, int target, bool with_bounds) {
  std::vector<double> lo, hi;
  if (with_bounds && !v.empty()) {
    Vec3 a = v[0], b = v[0];
    for (const Vec3& p : v)
      for (int k = 0; k < 3; ++k) {
        a[k] = std::min(a[k], p[k]);
        b[k] = std::max(b[k], p[k]);
      }
    lo = dvec(a);
    hi = dvec(b);
  }
  int view = addView(v.data(), v.size() * sizeof(Vec3), target);
  return addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, v.size(), TINYGLTF_TYPE_VEC3, lo, hi);
}

int Builder::floatAccessor(const std::vector<float>& v, int type, bool with_bounds) {
  int comps = type == TINYGLTF_TYPE_SCALAR ? 1 : type == TINYGLTF_TYPE_VEC2 ? 2 : type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
  std::size_t count = v.size() / static_cast<std::size_t>(comps);
  std::vector<double> lo, hi;
  if (with_bounds && count) {
    lo.assign(static_cast<std::size_t>(comps), 1e300);
    hi.assign(static_cast<std::size_t>(comps), -1e300);
    for (std::size_t i = 0; i < count; ++i)
      for (int k = 0; k < comps; ++k) {
        double x = v[i * static_cast<std::size_t>(comps) + static_cast<std::size_t>(k)];
        lo[static_cast<std::size_t>(k)] = std::min(lo[static_cast<std::size_t>(k)], x);
        hi[static_cast<std::size_t>(k)] = std::max(hi[static_cast<std::size_t>(k)], x);
      }
  }
  int view = addView(v.data(), v.size() * 4);
  return addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, count, type, lo, hi);
}

int Builder::indexAccessor(const std::vector<std::uint32_t>& idx, std::size_t vertex_count) {
  if (vertex_count <= 65535) {
    std::vector<std::uint16_t> s(idx.begin(), idx.end());
    int view = addView(s.data(), s.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    return addAccessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, s.size(), TINYGLTF_TYPE_SCALAR);
  }
  int view = addView(idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  return addAccessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, idx.size(), TINYGLTF_TYPE_SCALAR);
}

void Builder::useExtension(const std::string& name, bool required) {
  if (std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), name) == model.extensionsUsed.end())
    model.extensionsUsed.push_back(name);
  if (required &&
      std::find(model.extensionsRequired.begin(), model.extensionsRequired.end(), name) == model.extensionsRequired.end())
    model.extensionsRequired.push_back(name);
}

void Builder::warnNotCarried(const Node* n, const std::string& why) {
  std::string label = n->type->name + (n->def_name.empty() ? "" : " '" + n->def_name + "'");
  sink.warning(n->loc, label + " is not carried into glTF: " + why);
  if (report) ++report->not_carried[n->type->name];
}

// ---------------------------------------------------------------- materials and textures

float srgbToLinear(float c) {
  double v = std::clamp(static_cast<double>(c), 0.0, 1.0);
  return static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
}

Vec3 srgbToLinear(const Vec3& c) { return {srgbToLinear(c.x), srgbToLinear(c.y), srgbToLinear(c.z)}; }

// Material (clause 6.29) to metallic-roughness (docs/gltf.md): base colour = diffuseColor, alpha =
// 1 - transparency, metallic 0, roughness from shininess through the Blinn-Phong exponent
// n = 128 * shininess and the GGX roughness sqrt(sqrt(2 / (n + 2))), emissive = emissiveColor;
// the colours converted from sRGB to linear.
int Builder::exportMaterial(const Node* app, bool has_colors, bool double_sided, bool& unlit) {
  unlit = false;
  auto it = material_of_appearance.find({app, double_sided});
  if (it != material_of_appearance.end() && !has_colors) {
    unlit = model.materials[static_cast<std::size_t>(it->second)].extensions.count("KHR_materials_unlit") > 0;
    return it->second;
  }
  const Node* mat = app ? app->child("material") : nullptr;
  // Only a Material carries a material (clause 6.5); an unresolved EXTERNPROTO instance there
  // (its interface need not have any Material field) exports as no Material.
  if (mat && !(mat->type->builtin && mat->type->name == "Material")) mat = nullptr;
  // Materials are shared by value (below), except one that an animation drives: it keeps its own,
  // so that its channel moves only its shapes. (Rig exports share none: the rig's colour deltas
  // animate materials the tracks do not list.)
  bool own = !share_meshes;
  if (mat)
    for (const AnimTrack& t : tracks)
      if (t.target == mat) own = true;
  // An Appearance without texture gives what its Material gives: a file of thousands of Shapes,
  // each with its own Appearance around one USEd Material, builds and compares that material once.
  const bool plain = app && !app->child("texture") && !own;
  if (plain) {
    auto same = material_of_plain.find({mat, has_colors, double_sided});
    if (same != material_of_plain.end()) {
      unlit = model.materials[static_cast<std::size_t>(same->second)].extensions.count("KHR_materials_unlit") > 0;
      if (!has_colors) material_of_appearance[{app, double_sided}] = same->second;
      return same->second;
    }
  }
  tinygltf::Material m;
  if (!mat) {
    // No Material: VRML draws it unlit (clause 6.5: lighting off), in the texture or vertex colours, else white.
    unlit = true;
    m.name = "unlit";
    m.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
    m.pbrMetallicRoughness.metallicFactor = 0;
    m.pbrMetallicRoughness.roughnessFactor = 1;
    m.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
    useExtension("KHR_materials_unlit");
  } else {
    m.name = mat->def_name;
    Vec3 d = srgbToLinear(vec3Of(mat->value("diffuseColor")));
    float transparency = mat->value("transparency").asFloat();
    // Colour nodes replace the diffuse colour (clause 6.23): the factor becomes white.
    if (has_colors) d = Vec3(1, 1, 1);
    m.pbrMetallicRoughness.baseColorFactor = {d.x, d.y, d.z, 1.0 - transparency};
    m.pbrMetallicRoughness.metallicFactor = 0;
    double n = 128.0 * mat->value("shininess").asFloat();
    m.pbrMetallicRoughness.roughnessFactor = std::clamp(std::sqrt(std::sqrt(2.0 / (n + 2.0))), 0.0, 1.0);
    Vec3 e = srgbToLinear(vec3Of(mat->value("emissiveColor")));
    m.emissiveFactor = {e.x, e.y, e.z};
    if (transparency > 0) m.alphaMode = "BLEND";
  }
  if (app) {
    if (const Node* tex = app->child("texture")) {
      int t = exportTexture(tex);
      if (t >= 0) {
        m.pbrMetallicRoughness.baseColorTexture.index = t;
        const Node* tt = app->child("textureTransform");
        if (tt && tt->type->builtin && tt->type->name == "TextureTransform") {
          // Clause 6.53: Tc' = -C * S * R * C * T * Tc in (s, t); glTF's v runs down (v = 1 - t),
          // so the matrix is conjugated by that flip, then split into offset, rotation and scale.
          const auto& c = tt->value("center").floats();
          const auto& s = tt->value("scale").floats();
          const auto& tr = tt->value("translation").floats();
          double r = tt->value("rotation").asFloat();
          // M = T(-c) S R T(c) T(t), as a 2x3 affine [a b tx; d e ty].
          double cr = std::cos(r), sr = std::sin(r);
          double a = s[0] * cr, b = -s[0] * sr, dd = s[1] * sr, ee = s[1] * cr;
          double ox = c[0] + tr[0], oy = c[1] + tr[1];
          double tx = a * ox + b * oy - c[0], ty = dd * ox + ee * oy - c[1];
          // Conjugate by F(u, v) = (u, 1 - v), F = [[1,0,0],[0,-1,1],[0,0,1]]: G = F M F.
          double ga = a, gb = -b, gd = -dd, ge = ee;
          double gtx = b + tx, gty = 1 - ee - ty;
          // KHR_texture_transform: G = T(offset) R(rot) S(scale), R = [[cos, -sin], [sin, cos]].
          double sx = std::sqrt(ga * ga + gd * gd);
          double det = ga * ge - gb * gd;
          double sy = (det < 0 ? -1.0 : 1.0) * std::sqrt(gb * gb + ge * ge);
          double rot = std::atan2(gd, ga);
          bool representable = std::fabs(ga * gb + gd * ge) < 1e-6 * std::max(1.0, sx * std::fabs(sy));
          if (!representable)
            sink.warning(tt->loc, "TextureTransform with a non-uniform scale and a rotation has no exact "
                                  "KHR_texture_transform; it is approximated by its rotation and axis scales");
          tinygltf::Value::Object ext;
          ext["offset"] = tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(gtx), tinygltf::Value(gty)});
          ext["rotation"] = tinygltf::Value(rot);
          ext["scale"] = tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(sx), tinygltf::Value(sy)});
          m.pbrMetallicRoughness.baseColorTexture.extensions["KHR_texture_transform"] = tinygltf::Value(ext);
          useExtension("KHR_texture_transform");
        }
      }
    }
  }
  // solid FALSE: both sides visible (clause 6.23); part of the material in glTF, so a shape's
  // sidedness decides which material it shares.
  m.doubleSided = double_sided;
  // Materials are shared by value: files that give every Shape its own Appearance (or Material)
  // with the same fields get one glTF material for them all, not one each (a 3,000-shape KiCad
  // part had 3,000). The glTF name is the first one's.
  int idx = -1;
  if (!own) {
    std::string name = m.name;
    m.name.clear();
    std::ostringstream key;
    key.precision(9);
    for (double c : m.pbrMetallicRoughness.baseColorFactor) key << c << ' ';
    for (double c : m.emissiveFactor) key << c << ' ';
    key << m.pbrMetallicRoughness.roughnessFactor << ' ' << m.pbrMetallicRoughness.baseColorTexture.index << ' '
        << m.alphaMode << ' ' << m.doubleSided;
    for (int candidate : material_of_value[key.str()]) {
      tinygltf::Material other = model.materials[static_cast<std::size_t>(candidate)];
      other.name.clear();
      if (other == m) {
        idx = candidate;
        break;
      }
    }
    m.name = name;
    if (idx < 0) {
      model.materials.push_back(m);
      idx = static_cast<int>(model.materials.size() - 1);
      material_of_value[key.str()].push_back(idx);
      if (report) ++report->materials;
    }
  } else {
    model.materials.push_back(m);
    idx = static_cast<int>(model.materials.size() - 1);
    if (report) ++report->materials;
  }
  if (mat && !material_of_vrml.count(mat)) material_of_vrml[mat] = idx;
  if (!has_colors) material_of_appearance[{app, double_sided}] = idx;
  if (plain) material_of_plain[{mat, has_colors, double_sided}] = idx;
  return idx;
}

int Builder::exportTexture(const Node* tex) {
  const std::string& t = tex->type->name;
  std::string bytes, mime, key;
  if (t == "ImageTexture") {
    // Through the resolver: --root, the size cap and "never the network" hold for textures too.
    Resolver& resolver = opts.resolver ? *opts.resolver : *defaultFileResolver();
    UrlFieldRequest req;
    req.kind = ResourceKind::kTexture;
    req.max_bytes = kMaxImageFileBytes;
    req.fallback_base_dir = base_dir;
    req.have = [&](const std::string& file_key) { return texture_of_url.count(file_key) != 0; };
    std::size_t errors = sink.errorCount();
    std::string why;
    std::optional<UrlFetched> got = fetchUrlField(*tex, req, resolver, sink, &why);
    if (got && got->cached) return texture_of_url[got->ref.key];
    if (got) {
      const std::string& u = got->url;
      std::string& data = got->bytes;
      key = got->ref.key;
      bool png = data.size() > 8 && data.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
      bool jpg = data.size() > 3 && static_cast<unsigned char>(data[0]) == 0xFF &&
                 static_cast<unsigned char>(data[1]) == 0xD8;
      if (png || jpg) {
        bytes = std::move(data);
        mime = png ? "image/png" : "image/jpeg";
      } else {
        // glTF images are PNG or JPEG: other formats are decoded and written as PNG.
        Result<DecodedImage> img = decodeImage(data);
        if (!img.ok()) {
          sink.warning(tex->loc, "ImageTexture '" + u + "' cannot be decoded (" + img.error() + "); not carried");
          return -1;
        }
        bytes = img->image.encodePng();
        mime = "image/png";
      }
    }
    if (bytes.empty()) {
      if (sink.errorCount() == errors)
        sink.warning(tex->loc, "ImageTexture: no local image found for its url" + (why.empty() ? "" : " (" + why + ")") +
                                   "; the texture is not carried");
      if (report) ++report->not_carried["ImageTexture"];
      return -1;
    }
  } else if (t == "PixelTexture") {
    const auto& px = tex->value("image").ints();
    int w = px[0], h = px[1], comps = px[2];
    if (w <= 0 || h <= 0 || comps <= 0 || px.size() < 3 + static_cast<std::size_t>(w) * static_cast<std::size_t>(h))
      return -1;
    // SFImage rows run bottom to top (clause 5.5); PNG rows top to bottom.
    Image img(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        auto v = static_cast<std::uint32_t>(px[3 + static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)]);
        Rgba c;
        switch (comps) {
          case 1: c = {std::uint8_t(v), std::uint8_t(v), std::uint8_t(v), 255}; break;
          case 2: c = {std::uint8_t(v >> 8), std::uint8_t(v >> 8), std::uint8_t(v >> 8), std::uint8_t(v)}; break;
          case 3: c = {std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v), 255}; break;
          default: c = {std::uint8_t(v >> 24), std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)}; break;
        }
        img.set(x, h - 1 - y, c);
      }
    bytes = img.encodePng();
    mime = "image/png";
  } else {
    warnNotCarried(tex, "only ImageTexture and PixelTexture become glTF textures");
    return -1;
  }
  tinygltf::Image image;
  image.mimeType = mime;
  image.bufferView = addView(bytes.data(), bytes.size());
  model.images.push_back(image);
  tinygltf::Sampler sampler;
  sampler.wrapS = tex->value("repeatS").asBool() ? TINYGLTF_TEXTURE_WRAP_REPEAT : TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  sampler.wrapT = tex->value("repeatT").asBool() ? TINYGLTF_TEXTURE_WRAP_REPEAT : TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  model.samplers.push_back(sampler);
  tinygltf::Texture texture;
  texture.source = static_cast<int>(model.images.size() - 1);
  texture.sampler = static_cast<int>(model.samplers.size() - 1);
  model.textures.push_back(texture);
  int idx = static_cast<int>(model.textures.size() - 1);
  if (report) ++report->textures;
  if (!key.empty()) texture_of_url[key] = idx;
  return idx;
}

// ---------------------------------------------------------------- geometry

namespace {
// The texture coordinates a triangle mesh is written with (empty: none): only where a texture
// or the file's TextureCoordinate asks for them, and with t flipped, as VRML's t runs up from the
// bottom of the image and glTF's v runs down from the top.
std::vector<float> gltfTexcoords(const TriMesh& m, bool textured) {
  std::vector<float> uv;
  if (m.texcoords.empty() || !(textured || m.explicit_texcoords)) return uv;
  uv.reserve(m.texcoords.size() * 2);
  for (const auto& st : m.texcoords) uv.insert(uv.end(), {st[0], 1.0f - st[1]});
  return uv;
}
// Its vertex colours as written: linear (glTF 2.0 section 3.9.2).
std::vector<Vec3> linearColors(const TriMesh& m) {
  std::vector<Vec3> linear(m.colors.size());
  for (std::size_t i = 0; i < linear.size(); ++i) linear[i] = srgbToLinear(m.colors[i]);
  return linear;
}
}  // namespace

// The buffer grows geometrically by itself (ByteBuffer): a primitive's arrays are appended as
// they are.
bool Builder::addTriangles(tinygltf::Primitive& prim, const TriMesh& m, bool textured) {
  if (m.indices.empty()) return false;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = vec3Accessor(m.positions, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  if (!m.normals.empty()) prim.attributes["NORMAL"] = vec3Accessor(m.normals, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  if (std::vector<float> uv = gltfTexcoords(m, textured); !uv.empty()) {
    int view = addView(uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["TEXCOORD_0"] = addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, uv.size() / 2, TINYGLTF_TYPE_VEC2);
  }
  if (!m.colors.empty()) prim.attributes["COLOR_0"] = vec3Accessor(linearColors(m), TINYGLTF_TARGET_ARRAY_BUFFER, false);
  prim.indices = indexAccessor(m.indices, m.positions.size());
  return true;
}

namespace {
std::vector<Vec3> points3(const Node* coord) {
  std::vector<Vec3> out;
  if (!coord) return out;
  const auto& f = coord->value("point").floats();
  for (std::size_t i = 0; i + 2 < f.size(); i += 3) out.push_back({f[i], f[i + 1], f[i + 2]});
  return out;
}
}  // namespace

// IndexedLineSet (clause 6.24): each polyline becomes line segments between its points.
bool Builder::addLines(tinygltf::Primitive& prim, const Node& g) {
  std::vector<Vec3> pts = points3(g.child("coord"));
  const auto& ci = g.value("coordIndex").ints();
  std::vector<std::uint32_t> idx;
  std::int32_t prev = -1;
  for (std::int32_t i : ci) {
    if (i < 0 || static_cast<std::size_t>(i) >= pts.size()) {
      prev = -1;
      continue;
    }
    if (prev >= 0) idx.insert(idx.end(), {static_cast<std::uint32_t>(prev), static_cast<std::uint32_t>(i)});
    prev = i;
  }
  if (idx.empty() || pts.empty()) return false;
  prim.mode = TINYGLTF_MODE_LINE;
  prim.attributes["POSITION"] = vec3Accessor(pts, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  if (const Node* color = g.child("color"))
    if (g.value("colorPerVertex").asBool() && g.value("colorIndex").ints().empty()) {
      std::vector<Vec3> c = points3(nullptr);
      const auto& f = color->value("color").floats();
      for (std::size_t i = 0; i + 2 < f.size(); i += 3) c.push_back(srgbToLinear(Vec3{f[i], f[i + 1], f[i + 2]}));
      if (c.size() == pts.size()) prim.attributes["COLOR_0"] = vec3Accessor(c, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    }
  prim.indices = indexAccessor(idx, pts.size());
  return true;
}

bool Builder::addPoints(tinygltf::Primitive& prim, const Node& g) {
  std::vector<Vec3> pts = points3(g.child("coord"));
  if (pts.empty()) return false;
  prim.mode = TINYGLTF_MODE_POINTS;
  prim.attributes["POSITION"] = vec3Accessor(pts, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  if (const Node* color = g.child("color")) {
    std::vector<Vec3> c;
    const auto& f = color->value("color").floats();
    for (std::size_t i = 0; i + 2 < f.size(); i += 3) c.push_back(srgbToLinear(Vec3{f[i], f[i + 1], f[i + 2]}));
    if (c.size() == pts.size()) prim.attributes["COLOR_0"] = vec3Accessor(c, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  }
  return true;
}

namespace {
// A hash of what a triangle mesh's primitive holds, to find meshes written twice; equal keys are
// compared in full before sharing, so the hash need only spread well. Eight bytes at a time (a
// multiply-xorshift mix per word): hashing byte by byte was 6 % of a many-shape conversion.
std::uint64_t meshKey(const TriMesh& m, bool textured, int material) {
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  auto word = [&h](std::uint64_t w) {
    h = (h ^ w) * 0xff51afd7ed558ccdull;
    h ^= h >> 32;
  };
  auto mix = [&word](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= bytes; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + i, 8);
      word(w);
    }
    std::uint64_t tail = 0;
    if (bytes > i) std::memcpy(&tail, p + i, bytes - i);
    word(tail ^ (static_cast<std::uint64_t>(bytes) << 56));
  };
  mix(m.positions.data(), m.positions.size() * sizeof(Vec3));
  mix(m.normals.data(), m.normals.size() * sizeof(Vec3));
  mix(m.colors.data(), m.colors.size() * sizeof(Vec3));
  mix(m.texcoords.data(), m.texcoords.size() * sizeof(m.texcoords[0]));
  mix(m.indices.data(), m.indices.size() * 4);
  mix(&textured, sizeof textured);
  mix(&material, sizeof material);
  return h;
}
}  // namespace

// True when mesh `other` (one primitive made by addTriangles) holds exactly what `t` would be
// written as (the same conversions: gltfTexcoords, linearColors), byte for byte.
bool Builder::writtenAs(int other, const TriMesh& t, bool textured) {
  const tinygltf::Primitive& p = model.meshes[static_cast<std::size_t>(other)].primitives[0];
  if (p.mode != TINYGLTF_MODE_TRIANGLES || p.indices < 0) return false;
  auto same = [&](const char* name, const void* data, std::size_t count, std::size_t bytes) {
    auto it = p.attributes.find(name);
    if (count == 0) return it == p.attributes.end();
    if (it == p.attributes.end()) return false;
    const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(it->second)];
    return a.bufferView >= 0 && a.count == count && elementBytes(a) * count == bytes &&
           std::memcmp(accessorBytes(*this, a), data, bytes) == 0;
  };
  if (!same("POSITION", t.positions.data(), t.positions.size(), t.positions.size() * sizeof(Vec3)) ||
      !same("NORMAL", t.normals.data(), t.normals.size(), t.normals.size() * sizeof(Vec3)))
    return false;
  const std::vector<Vec3> linear = linearColors(t);
  if (!same("COLOR_0", linear.data(), linear.size(), linear.size() * sizeof(Vec3))) return false;
  const std::vector<float> uv = gltfTexcoords(t, textured);
  if (!same("TEXCOORD_0", uv.data(), uv.size() / 2, uv.size() * 4)) return false;
  const tinygltf::Accessor& ia = model.accessors[static_cast<std::size_t>(p.indices)];
  return ia.bufferView >= 0 && ia.count == t.indices.size() && readIndices(*this, ia) == t.indices;
}

int Builder::exportShape(const Node* shape) {
  auto cached = mesh_of_shape.find(shape);
  if (cached != mesh_of_shape.end()) return cached->second;
  const Node* g = shape->child("geometry");
  if (!g) return -1;
  const Node* app = shape->child("appearance");
  bool textured = app && app->child("texture");
  tinygltf::Primitive prim;
  ShapeRecord rec;
  rec.shape = shape;
  rec.geometry = g;
  const std::string& t = g->type->name;
  bool has_colors = false;
  bool double_sided = false;
  if (!g->type->builtin) {
    warnNotCarried(g, "an unexpanded PROTO instance has no known geometry");
    return -1;
  }
  if (t == "IndexedLineSet") {
    if (!addLines(prim, *g)) return -1;
    has_colors = prim.attributes.count("COLOR_0") != 0;
    rec.coord = g->child("coord");
    rec.points_are_vertices = true;
  } else if (t == "PointSet") {
    if (!addPoints(prim, *g)) return -1;
    has_colors = prim.attributes.count("COLOR_0") != 0;
    rec.coord = g->child("coord");
    rec.points_are_vertices = true;
  } else if (t == "Text") {
    warnNotCarried(g, "glTF has no text; convert the text to geometry first");
    return -1;
  } else {
    MeshOptions mo;
    mo.segments = opts.segments;
    mo.default_texcoords = textured;
    mo.corner_map = keep_corner_map;
    // Scene conversion writes flat faces without NORMAL (docs/gltf.md); a rig keeps its normals
    // (its morph targets move them).
    mo.omit_flat_normals = !keep_corner_map;
    if (!buildGeometry(*g, rec.tri, sink, mo)) {
      warnNotCarried(g, "not a geometry node glTF can hold");
      return -1;
    }
    if (rec.tri.indices.empty()) return -1;
    if (t == "IndexedFaceSet") rec.coord = g->child("coord");
    has_colors = !rec.tri.colors.empty();
    // solid FALSE: both sides visible (clause 6.23); lines and points have no sides.
    double_sided = (t == "IndexedFaceSet" || t == "ElevationGrid" || t == "Extrusion") && !rec.tri.solid;
    // Shapes with equal geometry and the same material share one glTF mesh (instanced by their
    // nodes), unless an animation moves the geometry (a rig export, which adds morph targets to
    // its meshes, shares none).
    bool shareable = share_meshes;
    // The geometry's property nodes (a Box or Sphere has none).
    auto part = [g](std::string_view f) { return g->findField(f) >= 0 ? g->child(f) : nullptr; };
    for (const AnimTrack& tr : tracks)
      if (tr.target && (tr.target == g || tr.target == part("coord") || tr.target == part("normal") ||
                        tr.target == part("color") || tr.target == part("texCoord")))
        shareable = false;
    std::uint64_t key = 0;
    if (shareable) {
      bool unlit = false;
      prim.material = exportMaterial(app, has_colors, double_sided, unlit);
      key = meshKey(rec.tri, textured, prim.material);
      for (int other : mesh_of_geometry[key]) {
        if (model.meshes[static_cast<std::size_t>(other)].primitives[0].material == prim.material &&
            writtenAs(other, rec.tri, textured)) {
          mesh_of_shape[shape] = other;
          if (report) ++report->shared_meshes;
          return other;
        }
      }
    }
    if (!addTriangles(prim, rec.tri, textured)) return -1;
    if (opts.draco && !dracoCompress(*this, prim, rec.tri, sink)) return -1;
    if (shareable) mesh_of_geometry[key].push_back(static_cast<int>(model.meshes.size()));
    // Nothing animates a shareable mesh, and later shapes are compared with its written bytes
    // (writtenAs), so the built mesh is done with: its memory goes to the next shape's (a
    // many-shape file otherwise held every mesh twice, built and written, to the end). Draco's
    // bytes are not the mesh's, so those meshes are kept for the comparison.
    if (shareable && !opts.draco) rec.tri = TriMesh{};
  }
  bool unlit = false;
  if (prim.material < 0) prim.material = exportMaterial(app, has_colors, double_sided, unlit);
  tinygltf::Mesh mesh;
  mesh.name = !g->def_name.empty() ? g->def_name : shape->def_name;
  mesh.primitives.push_back(std::move(prim));
  model.meshes.push_back(std::move(mesh));
  rec.mesh = static_cast<int>(model.meshes.size() - 1);
  mesh_of_shape[shape] = rec.mesh;
  shape_of_mesh[rec.mesh] = shapes.size();
  shapes.push_back(std::move(rec));
  if (report) {
    ++report->meshes;
    ++report->primitives;
  }
  return static_cast<int>(model.meshes.size() - 1);
}

// ---------------------------------------------------------------- lights and cameras

int Builder::exportLight(const Node* n) {
  tinygltf::Light l;
  l.name = n->def_name;
  Vec3 c = srgbToLinear(vec3Of(n->value("color")));
  l.color = {c.x, c.y, c.z};
  l.intensity = n->value("intensity").asFloat();
  const std::string& t = n->type->name;
  if (!n->value("on").asBool()) l.intensity = 0;
  if (t == "DirectionalLight") {
    l.type = "directional";
  } else if (t == "PointLight") {
    l.type = "point";
    l.range = n->value("radius").asFloat();
  } else {
    l.type = "spot";
    l.range = n->value("radius").asFloat();
    l.spot.outerConeAngle = std::min(1.5707963, static_cast<double>(n->value("cutOffAngle").asFloat()));
    l.spot.innerConeAngle = std::min(l.spot.outerConeAngle * 0.999, static_cast<double>(n->value("beamWidth").asFloat()));
  }
  model.lights.push_back(l);
  int light = static_cast<int>(model.lights.size() - 1);
  // glTF lights shine down their node's -Z; VRML's carry a location and a direction.
  tinygltf::Node node;
  node.name = nodeName(n);
  if (t != "DirectionalLight") node.translation = dvec(vec3Of(n->value("location")));
  if (t != "PointLight") {
    Vec3 d = normalize(vec3Of(n->value("direction")));
    Vec3 from(0, 0, -1);
    Vec3 axis = cross(from, d);
    double angle = std::acos(std::clamp(static_cast<double>(dot(from, d)), -1.0, 1.0));
    Quat q = length(axis) > 1e-9f ? Quat::fromAxisAngle(axis.x, axis.y, axis.z, angle)
                                  : (dot(from, d) < 0 ? Quat::fromAxisAngle(0, 1, 0, 3.14159265358979) : Quat{});
    if (!isIdentity(q)) node.rotation = dquat(q);
  }
  tinygltf::Value::Object ext;
  ext["light"] = tinygltf::Value(light);
  node.extensions["KHR_lights_punctual"] = tinygltf::Value(ext);
  useExtension("KHR_lights_punctual");
  if (t == "DirectionalLight")
    sink.note(n->loc, "DirectionalLight lights only its siblings in VRML; a glTF light lights the whole scene");
  model.nodes.push_back(std::move(node));
  return static_cast<int>(model.nodes.size() - 1);
}

int Builder::exportViewpoint(const Node* n) {
  tinygltf::Camera cam;
  cam.type = "perspective";
  cam.name = n->value("description").asString();
  cam.perspective.yfov = n->value("fieldOfView").asFloat();
  cam.perspective.znear = 0.01;
  cam.perspective.zfar = 1e6;  // VRML has no far plane by default; glTF wants a positive one when given
  model.cameras.push_back(cam);
  tinygltf::Node node;
  node.name = n->def_name.empty() ? cam.name : n->def_name;
  node.camera = static_cast<int>(model.cameras.size() - 1);
  node.translation = dvec(vec3Of(n->value("position")));
  Quat q = rotationOf(n->value("orientation"));
  if (!isIdentity(q)) node.rotation = dquat(q);
  model.nodes.push_back(std::move(node));
  return static_cast<int>(model.nodes.size() - 1);
}

// ---------------------------------------------------------------- the node hierarchy

// Clause 6.52: M = T * C * R * SR * S * SR^-1 * C^-1. Without a scaleOrientation this is one glTF
// node, T' = T + C - R (S * C), R, S. With one, three nodes: (T + C, R * SR), (S), (-(SR^-1 C), SR^-1).
int Builder::exportTransform(const Node* n, int depth) {
  TransformRecord rec;
  rec.vrml = n;
  Vec3 t = vec3Of(n->value("translation"));
  Quat r = rotationOf(n->value("rotation"));
  Vec3 s = vec3Of(n->value("scale"));
  rec.center = vec3Of(n->value("center"));
  rec.scale_orientation = rotationOf(n->value("scaleOrientation"));
  rec.split = !isIdentity(rec.scale_orientation);
  std::vector<int> kids;
  exportChildren(n->value("children"), kids, depth);
  tinygltf::Node outer;
  outer.name = nodeName(n);
  if (!rec.split) {
    Vec3 tt = t + rec.center - r.rotate(mul(s, rec.center));
    if (!(tt == Vec3{})) outer.translation = dvec(tt);
    if (!isIdentity(r)) outer.rotation = dquat(r);
    if (!(s == Vec3{1, 1, 1})) outer.scale = dvec(s);
    outer.children = std::move(kids);
    model.nodes.push_back(std::move(outer));
    rec.outer = static_cast<int>(model.nodes.size() - 1);
  } else {
    tinygltf::Node inner, middle;
    inner.name = nodeName(n) + "_uncenter";
    Quat so_inv = rec.scale_orientation.conjugate();
    inner.rotation = dquat(so_inv);
    Vec3 it = -so_inv.rotate(rec.center);
    if (!(it == Vec3{})) inner.translation = dvec(it);
    inner.children = kids;
    model.nodes.push_back(std::move(inner));
    rec.inner = static_cast<int>(model.nodes.size() - 1);
    middle.name = nodeName(n) + "_scale";
    middle.scale = dvec(s);
    middle.children = {rec.inner};
    model.nodes.push_back(std::move(middle));
    rec.middle = static_cast<int>(model.nodes.size() - 1);
    outer.translation = dvec(t + rec.center);
    outer.rotation = dquat(r * rec.scale_orientation);
    outer.children = {rec.middle};
    model.nodes.push_back(std::move(outer));
    rec.outer = static_cast<int>(model.nodes.size() - 1);
  }
  transforms[n] = rec;
  return rec.outer;
}

void Builder::exportChildren(const FieldValue& children, std::vector<int>& out, int depth) {
  for (const Node* c : children.nodes()) {
    int k = exportNode(c, depth + 1);
    if (k >= 0) out.push_back(k);
  }
}

int Builder::exportNode(const Node* n, int depth) {
  if (!n || depth > 512) return -1;
  // Every USE becomes a copy in glTF (a node has one parent): the expanded tree is bounded.
  if (++expanded_nodes > opts.max_expanded_nodes) {
    if (expanded_nodes == opts.max_expanded_nodes + 1)
      sink.error(n->loc, "the scene has more than " + std::to_string(opts.max_expanded_nodes) +
                             " nodes once every USE and PROTO instance is expanded (the expanded-node limit; raise it "
                             "with --max-expanded)");
    return -1;
  }
  if (!n->type->builtin) {
    warnNotCarried(n, "an EXTERNPROTO that was not resolved cannot be expanded");
    return -1;
  }
  const std::string& t = n->type->name;
  if (t == "Transform") return exportTransform(n, depth);
  if (t == "Shape") {
    int mesh = exportShape(n);
    if (mesh < 0) return -1;
    tinygltf::Node node;
    node.name = nodeName(n);
    node.mesh = mesh;
    model.nodes.push_back(std::move(node));
    int idx = static_cast<int>(model.nodes.size() - 1);
    // The record of the mesh, by index (a scan of every shape per instance was quadratic).
    auto rec = shape_of_mesh.find(mesh);
    if (rec != shape_of_mesh.end()) shapes[rec->second].nodes.push_back(idx);
    return idx;
  }
  if (t == "Group" || t == "Anchor" || t == "Billboard" || t == "Collision" || t == "Switch" || t == "LOD") {
    tinygltf::Node node;
    node.name = nodeName(n);
    std::vector<int> kids;
    if (t == "Switch") {
      int which = n->value("whichChoice").asInt();
      const auto& choice = n->value("choice").nodes();
      for (std::size_t i = 0; i < choice.size(); ++i) {
        if (static_cast<int>(i) == which) {
          int k = exportNode(choice[i], depth + 1);
          if (k >= 0) kids.push_back(k);
        } else if (choice[i]) {
          warnNotCarried(choice[i], "a Switch choice that is not shown (whichChoice " + std::to_string(which) + ")");
        }
      }
    } else if (t == "LOD") {
      const auto& level = n->value("level").nodes();
      for (std::size_t i = 0; i < level.size(); ++i) {
        if (i == 0) {
          int k = exportNode(level[i], depth + 1);
          if (k >= 0) kids.push_back(k);
        } else if (level[i]) {
          warnNotCarried(level[i], "LOD level " + std::to_string(i) + " (only the most detailed level is exported)");
        }
      }
    } else {
      exportChildren(n->value("children"), kids, depth);
      if (t == "Billboard") sink.warning(n->loc, "Billboard: its turning toward the viewer is not carried into glTF");
      if (t == "Anchor") sink.warning(n->loc, "Anchor: its link is not carried into glTF (its children are)");
    }
    node.children = kids;
    model.nodes.push_back(std::move(node));
    return static_cast<int>(model.nodes.size() - 1);
  }
  if (t == "DirectionalLight" || t == "PointLight" || t == "SpotLight") return exportLight(n);
  if (t == "Viewpoint") return exportViewpoint(n);
  if (t == "WorldInfo") return -1;  // carried into asset.extras
  if (t == "Inline") {
    auto sub = inline_scenes.find({n->loc.file, n->loc.line, n->loc.col});
    if (sub == inline_scenes.end()) {
      warnNotCarried(n, "its file was not read (read Inline files with --inline)");
      return -1;
    }
    // The inlined file's root nodes become this node's children (clause 6.25: an Inline is a
    // Group of the file's nodes); its textures are found relative to its own folder.
    const Scene& s = *sub->second;
    std::string saved_base = base_dir;
    fs::path sp(fileName(s.file));
    base_dir = sp.has_parent_path() ? sp.parent_path().string() : ".";
    tinygltf::Node node;
    node.name = n->def_name.empty() ? sp.stem().string() : n->def_name;
    std::vector<int> kids;
    for (const Node* r : s.root.rootNodes()) {
      int k = exportNode(r, depth + 1);
      if (k >= 0) kids.push_back(k);
    }
    base_dir = saved_base;
    node.children = kids;
    model.nodes.push_back(std::move(node));
    return static_cast<int>(model.nodes.size() - 1);
  }
  // TimeSensors and interpolators whose animation is converted are carried as animations.
  if (animated_nodes.count(n)) return -1;
  // Everything else has no glTF equivalent: sensors, Script, other interpolators, Sound,
  // Background, Fog, NavigationInfo.
  warnNotCarried(n, "glTF has no equivalent");
  return -1;
}

void Builder::exportScene(const Scene& s) {
  // Room for the glTF objects at once, from the file's node counts: a many-shape file makes tens
  // of thousands of accessors (416 bytes each in tinygltf), and vectors grown by doubling spent a
  // third of such a conversion having the system zero the pages of each larger copy. A USE makes
  // more nodes than this counts; those few grow the vectors as usual.
  // The binary buffer likewise, from the geometry's sizes: a buffer grown by doubling copies
  // everything into fresh pages each time (a tenth of a many-shape conversion). What it cannot
  // see (normals split at creases, a Coordinate used twice) grows it as usual; an estimate too
  // large costs address space only, as pages are made when written.
  {
    std::size_t shape_nodes = 0, group_nodes = 0;
    std::size_t bin_estimate = 0;  // Unit: bytes.
    auto count = [&](const Node& n, const char* field) {
      const FieldValue* v = n.get(field);
      return v ? v->elementCount() : 0;
    };
    for (const Node& n : s.allNodes()) {
      if (!n.type) continue;
      const std::string& t = n.type->name;
      if (t == "Shape") ++shape_nodes;
      else if (t == "Transform" || t == "Group" || t == "Anchor" || t == "Billboard" || t == "Collision" || t == "Switch" ||
               t == "LOD" || t == "Inline")
        ++group_nodes;
      else if (t == "Coordinate") bin_estimate += 24 * count(n, "point");  // float32 positions and normals
      else if (t == "Normal") bin_estimate += 12 * count(n, "vector");
      else if (t == "TextureCoordinate") bin_estimate += 8 * count(n, "point");
      else if (t == "Color") bin_estimate += 16 * count(n, "color");  // RGBA float32
      else if (t == "IndexedFaceSet" || t == "IndexedLineSet") bin_estimate += 5 * count(n, "coordIndex");
    }
    // An estimate short of the size costs a copy of the whole buffer, one beyond it nothing: every
    // point with a normal; indices of 4 bytes, 3(n - 2) of them for a polygon's n + 1 entries (a
    // quadrilateral: 24 bytes for 5 entries); views 4-byte aligned.
    if (bin.empty()) bin.reserve(bin_estimate + 4 * shape_nodes);
    // Per shape: one mesh, and at most five accessors and views (positions, normals, texture
    // coordinates, colours, indices); most have three.
    // (One more mesh and node: --meshopt's joined mesh and its holder, which would otherwise
    // move every mesh and node to a new block at the end.)
    model.meshes.reserve(model.meshes.size() + shape_nodes + 1);
    model.nodes.reserve(model.nodes.size() + shape_nodes + group_nodes + 2);
    model.accessors.reserve(model.accessors.size() + 3 * shape_nodes);
    model.bufferViews.reserve(model.bufferViews.size() + 3 * shape_nodes);
  }
  base_dir = fs::path(fileName(s.file)).has_parent_path() ? fs::path(fileName(s.file)).parent_path().string() : ".";
  tinygltf::Scene scene;
  scene.name = fs::path(fileName(s.file)).stem().string();
  if (scene.name.empty()) scene.name = "scene";
  for (const Statement& st : s.root.statements) {
    if (st.kind != Statement::Kind::kNode) continue;
    const Node* n = st.node;
    if (n->type->builtin && n->type->name == "WorldInfo") {
      tinygltf::Value::Object extras;
      extras["title"] = tinygltf::Value(n->value("title").asString());
      tinygltf::Value::Array info;
      for (const std::string& i : n->value("info").strings()) info.push_back(tinygltf::Value(i));
      extras["info"] = tinygltf::Value(info);
      model.asset.extras = tinygltf::Value(extras);
    }
    int k = exportNode(n, 0);
    if (k >= 0) scene.nodes.push_back(k);
  }
  model.scenes.push_back(scene);
  model.defaultScene = 0;
}

namespace {

std::string base64(const ByteBuffer& d) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((d.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < d.size(); i += 3) {
    std::uint32_t v = static_cast<std::uint32_t>(d[i]) << 16;
    if (i + 1 < d.size()) v |= static_cast<std::uint32_t>(d[i + 1]) << 8;
    if (i + 2 < d.size()) v |= d[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < d.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < d.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

// glTF strings are JSON strings, which must be UTF-8 (glTF 2.0 section 3.2; RFC 8259 section 8.1).
// VRML97 text is UTF-8 too (clause 4.1), but files in the wild hold Latin-1 names and titles: those
// bytes are read as Latin-1, and the count of strings so changed is returned for one warning.
struct Utf8Fixer {
  std::size_t fixed = 0;
  std::string first;  // the first string changed, for the warning
  void fix(std::string& s) {
    if (isUtf8(s)) return;
    s = toUtf8(s);
    if (fixed++ == 0) first = s;
  }
  tinygltf::Value fix(const tinygltf::Value& v) {
    if (v.IsString()) {
      std::string t = v.Get<std::string>();
      fix(t);
      return tinygltf::Value(std::move(t));
    }
    if (v.IsArray()) {
      tinygltf::Value::Array a;
      for (std::size_t i = 0; i < v.ArrayLen(); ++i) a.push_back(fix(v.Get(static_cast<int>(i))));
      return tinygltf::Value(std::move(a));
    }
    if (v.IsObject()) {
      tinygltf::Value::Object o;
      for (const std::string& k : v.Keys()) {
        std::string key = k;
        fix(key);
        o[key] = fix(v.Get(k));
      }
      return tinygltf::Value(std::move(o));
    }
    return v;
  }
  void fix(tinygltf::Model& m) {
    auto names = [&](auto& list) {
      for (auto& x : list) {
        fix(x.name);
        x.extras = fix(x.extras);
      }
    };
    names(m.nodes);
    names(m.meshes);
    names(m.materials);
    names(m.animations);
    names(m.scenes);
    names(m.cameras);
    names(m.lights);
    names(m.textures);
    names(m.images);
    names(m.accessors);
    names(m.bufferViews);
    for (auto& im : m.images) fix(im.uri);
    m.asset.extras = fix(m.asset.extras);
  }
};

}  // namespace

// The JSON is written from the model by writeModelJson (json_out.cpp), which also writes what
// tinygltf's model has no place for: buffer 0's size (and, for .gltf, its data URI), and for
// meshopt the fallback buffer and each view's EXT_meshopt_compression. The binary data stays out
// of the model (no copies of large meshes). A .glb is a 12-byte header, the JSON chunk (padded
// with spaces) and the BIN chunk (padded with zeros), glTF 2.0 section 4.4.
bool Builder::finish(GltfBytes& bytes) {
  GltfBytes::Parts& out = bytes.parts();
  model.asset.version = "2.0";
  model.asset.generator = kGenerator;
  if (opts.meshopt && share_meshes && !opts.keep_nodes) {
    std::size_t joined = mergeStaticMeshes(*this);
    if (report && joined) {
      report->merged_primitives = joined;
      report->meshes = model.meshes.size();
      report->primitives = 0;
      for (const auto& m : model.meshes) report->primitives += m.primitives.size();
    }
  }
  if (opts.meshopt && !meshoptCompress(*this, sink)) return false;
  ByteBuffer data = std::move(bin);
  if (!data.empty()) model.buffers.insert(model.buffers.begin(), tinygltf::Buffer{});
  Utf8Fixer utf8;
  utf8.fix(model);
  if (utf8.fixed)
    sink.warning({}, "glTF: " + std::to_string(utf8.fixed) + " name(s) or text(s) were not UTF-8 (the first: '" +
                         utf8.first + "'); their other bytes were read as Latin-1");
  out.bin.clear();
  out.pad = 0;
  if (!opts.binary) {
    // A .gltf is for people to read: the same JSON, indented.
    std::string uri = data.empty() ? std::string() : "data:application/octet-stream;base64," + base64(data);
    nlohmann::json j = nlohmann::json::parse(writeModelJson(*this, data.size(), uri), nullptr, false);
    if (j.is_discarded()) {
      sink.error({}, "glTF: the JSON written is not valid");
      return false;
    }
    out.head = j.dump(2);
  } else {
    // GLB (glTF 2.0 spec, section 4.4): a 12-byte header, the JSON chunk padded with spaces, the
    // BIN chunk padded with zeros, each chunk 4-byte aligned and headed by its length and type.
    std::string json = writeModelJson(*this, data.size(), {});
    while (json.size() % 4) json += ' ';
    std::size_t bin_len = (data.size() + 3) / 4 * 4;
    std::size_t total = 12 + 8 + json.size() + (data.empty() ? 0 : 8 + bin_len);
    std::string& head = out.head;
    head.clear();
    head.reserve(12 + 8 + json.size() + 8);
    auto put = [&](std::uint32_t v) { head.append(reinterpret_cast<const char*>(&v), 4); };
    head += "glTF";
    put(2);
    put(static_cast<std::uint32_t>(total));
    put(static_cast<std::uint32_t>(json.size()));
    head += "JSON";
    head += json;
    if (!data.empty()) {
      put(static_cast<std::uint32_t>(bin_len));
      head.append("BIN\0", 4);
      out.pad = bin_len - data.size();
      out.bin = std::move(data);
    }
  }
  if (report) {
    report->nodes = model.nodes.size();
    report->bytes = bytes.size();
  }
  return true;
}

}  // namespace iface::gltf_detail

namespace iface {

namespace {

// A CoordinateInterpolator -> Coordinate.point route whose key values hold a whole number of
// points per key, but not the Coordinate's number (legal: the interpolator replaces the points,
// clause 6.13; a placeholder Coordinate is common in exported morph heads).
struct CoordReplacement {
  const Route* route;
  std::size_t points;  // per key
};
std::vector<CoordReplacement> coordReplacements(const Scene& s) {
  std::vector<CoordReplacement> out;
  std::set<const Route*> seen;
  for (const Route* r : gltf_detail::sceneRoutes(s)) {
    if (!r->from || !r->to || !r->from->type->builtin || !r->to->type->builtin) continue;
    if (r->from->type->name != "CoordinateInterpolator" || r->to->type->name != "Coordinate") continue;
    if (r->to_event != "point" && r->to_event != "set_point") continue;
    if (r->from_event != "value_changed" && r->from_event != "value") continue;
    const std::size_t keys = r->from->value("key").floats().size();
    const std::size_t values = r->from->value("keyValue").floats().size();
    if (keys == 0 || values % (3 * keys) != 0) continue;
    const std::size_t per_key = values / (3 * keys);
    if (per_key != r->to->value("point").elementCount() && per_key > 0) out.push_back({r, per_key});
  }
  return out;
}

}  // namespace

GltfBytes::GltfBytes() : parts_(std::make_unique<Parts>()) {}
GltfBytes::~GltfBytes() = default;
GltfBytes::GltfBytes(GltfBytes&&) noexcept = default;
GltfBytes& GltfBytes::operator=(GltfBytes&&) noexcept = default;

std::vector<std::string_view> GltfBytes::pieces() const {
  static constexpr char kZeros[4] = {0, 0, 0, 0};
  std::vector<std::string_view> v;
  if (!parts_) return v;
  if (!parts_->head.empty()) v.emplace_back(parts_->head);
  if (!parts_->bin.empty()) v.emplace_back(reinterpret_cast<const char*>(parts_->bin.data()), parts_->bin.size());
  if (parts_->pad) v.emplace_back(kZeros, parts_->pad);
  return v;
}

std::size_t GltfBytes::size() const { return parts_ ? parts_->head.size() + parts_->bin.size() + parts_->pad : 0; }

std::string GltfBytes::joined() const {
  std::string s;
  s.reserve(size());
  for (std::string_view p : pieces()) s += p;
  return s;
}

bool sceneToGltf(const Scene& scene, const GltfOptions& opts, std::string& out, GltfReport* report,
                 DiagnosticSink& sink) {
  GltfBytes bytes;
  bool ok = sceneToGltf(scene, opts, bytes, report, sink);
  out = ok ? bytes.joined() : std::string();
  return ok;
}

bool sceneToGltf(const Scene& scene, const GltfOptions& opts, GltfBytes& out, GltfReport* report,
                 DiagnosticSink& sink) {
  // The expanded view copies the scene: only worth it when there are PROTOs to expand, or when
  // a Coordinate's points must be replaced by its interpolator's first key (below).
  bool has_protos = hasProtoInstances(scene);
  bool replace_points = !coordReplacements(scene).empty();
  std::unique_ptr<Scene> expanded_copy = has_protos || replace_points ? expandPrototypes(scene, sink) : nullptr;
  const Scene& expanded = expanded_copy ? *expanded_copy : scene;
  if (replace_points) {
    for (const CoordReplacement& c : coordReplacements(expanded)) {
      Node* coord = c.route->to;
      const Node* interp = c.route->from;
      std::size_t had = coord->value("point").elementCount();
      const auto& kv = interp->value("keyValue").floats();
      std::vector<float> first(kv.begin(), kv.begin() + static_cast<std::ptrdiff_t>(3 * c.points));
      coord->set("point", FieldValue::ofFloats(FieldType::MFVec3f, std::move(first)));
      std::string label = "CoordinateInterpolator" + (interp->def_name.empty() ? "" : " '" + interp->def_name + "'");
      sink.note(interp->loc, label + " replaces the " + std::to_string(had) + " points of its Coordinate with " +
                                 std::to_string(c.points) + " per key: its first key is the base mesh");
    }
  }
  gltf_detail::Builder b(opts, sink, report);
  // Inline files read by the parser (--inline), each as its own expanded view, found by the
  // Inline's position. Their animations are converted like the main file's.
  std::vector<std::unique_ptr<Scene>> inline_views;
  std::vector<const Scene*> inline_list;
  std::map<const Scene*, const Scene*> view_of;
  std::function<void(const Scene&)> gather = [&](const Scene& s) {
    for (const auto& [inl, sub] : s.inlined) {
      auto seen = view_of.find(sub);
      if (seen == view_of.end()) {
        const Scene* view = sub;
        if (hasProtoInstances(*sub)) {
          inline_views.push_back(expandPrototypes(*sub, sink));
          view = inline_views.back().get();
        }
        seen = view_of.emplace(sub, view).first;
        inline_list.push_back(view);
        gather(*sub);
      }
      b.inline_scenes[{inl->loc.file, inl->loc.line, inl->loc.col}] = seen->second;
    }
  };
  gather(scene);
  b.analyseAnimation(expanded);
  for (const Scene* s : inline_list) b.analyseAnimation(*s);
  for (const auto& t : b.tracks) b.keep_corner_map = b.keep_corner_map || t.target->type->name == "Coordinate";
  b.share_meshes = true;
  b.exportScene(expanded);
  b.exportAnimation();
  std::vector<const Scene*> all = {&expanded};
  all.insert(all.end(), inline_list.begin(), inline_list.end());
  for (const Scene* s : all)
    for (const Route* rp : gltf_detail::sceneRoutes(*s))
      if (!b.converted_routes.count(rp)) {
        const Route& r = *rp;
        sink.warning(r.loc, "ROUTE " + r.from_node + "." + r.from_event + " TO " + r.to_node + "." + r.to_event +
                                " is not carried into glTF (events do not exist there)");
        if (report) ++report->not_carried["ROUTE"];
      }
  // The meshes as built were needed to find equal ones and to make morph targets; their bytes are
  // in the buffer now, and the memory goes to what finish() makes.
  for (auto& rec : b.shapes) rec.tri = TriMesh{};
  return b.finish(out);
}

}  // namespace iface
