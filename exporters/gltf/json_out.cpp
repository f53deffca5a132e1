// The glTF JSON chunk written straight from the model (glTF 2.0 section 5, "Properties
// Reference"), in one pass into one string.
//
// Why not tinygltf's writer: it builds a std::map-based JSON tree of the whole model and then
// prints it; for a scene of thousands of meshes that tree was a fifth of a conversion's time
// (docs/gltf.md, "Speed"), and the bufferView extensions EXT_meshopt_compression needs and the
// node-less channels of KHR_animation_pointer were patched into a re-parse of its text. The
// rules of what is left out mirror tinygltf 2.7's (defaults omitted, an all-default
// pbrMetallicRoughness omitted, an animation without channels dropped), so readers see the same
// model; the keys come in the specification's order instead of sorted.
#include <charconv>
#include <cmath>
#include <string_view>

#include "exporters/gltf/builder.h"
#include "iface/base/text.h"

namespace iface::gltf_detail {

namespace {

class JsonOut {
 public:
  explicit JsonOut(std::string& s) : s_(s) {}

  void beginObject() { open('{'); }
  void endObject() { close('}'); }
  void beginArray() { open('['); }
  void endArray() { close(']'); }
  void key(std::string_view k) {
    comma();
    string(k);
    s_ += ':';
    comma_ = false;
  }
  void value(std::string_view v) {
    comma();
    string(v);
    comma_ = true;
  }
  void value(bool v) {
    comma();
    s_ += v ? "true" : "false";
    comma_ = true;
  }
  void value(long long v) {
    comma();
    char buf[24];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    s_.append(buf, r.ptr);
    comma_ = true;
  }
  void value(int v) { value(static_cast<long long>(v)); }
  void value(std::size_t v) { value(static_cast<long long>(v)); }
  // A double in its shortest form that reads back to the same double; JSON has no NaN or
  // infinity, so those are null (as nlohmann::json writes them).
  void value(double v) {
    comma();
    if (!std::isfinite(v)) {
      s_ += "null";
    } else {
      char buf[32];
      auto r = std::to_chars(buf, buf + sizeof buf, v);
      s_.append(buf, r.ptr);
    }
    comma_ = true;
  }
  template <class T>
  void member(std::string_view k, const T& v) {
    key(k);
    value(v);
  }
  void member(std::string_view k, const char* v) {
    key(k);
    value(std::string_view(v));
  }
  template <class T>
  void array(std::string_view k, const std::vector<T>& v) {
    key(k);
    beginArray();
    for (const T& x : v) value(x);
    endArray();
  }

 private:
  void comma() {
    if (comma_) s_ += ',';
  }
  void open(char c) {
    comma();
    s_ += c;
    comma_ = false;
  }
  void close(char c) {
    s_ += c;
    comma_ = true;
  }
  // RFC 8259 section 7 (the project's one JSON string writer, text.h); every name is valid UTF-8
  // by then (finish() fixes those that are not).
  void string(std::string_view v) { appendJsonString(s_, v); }

  std::string& s_;
  bool comma_ = false;
};

// tinygltf::Value as JSON; null and binary values have no JSON form (false: write nothing), and
// arrays and objects leave such members out (as tinygltf does).
bool writable(const tinygltf::Value& v) {
  return v.Type() != tinygltf::NULL_TYPE && v.Type() != tinygltf::BINARY_TYPE;
}
void writeValue(JsonOut& o, const tinygltf::Value& v) {
  switch (v.Type()) {
    case tinygltf::REAL_TYPE: o.value(v.Get<double>()); break;
    case tinygltf::INT_TYPE: o.value(v.Get<int>()); break;
    case tinygltf::BOOL_TYPE: o.value(v.Get<bool>()); break;
    case tinygltf::STRING_TYPE: o.value(std::string_view(v.Get<std::string>())); break;
    case tinygltf::ARRAY_TYPE:
      o.beginArray();
      for (const tinygltf::Value& e : v.Get<tinygltf::Value::Array>())
        if (writable(e)) writeValue(o, e);
      o.endArray();
      break;
    case tinygltf::OBJECT_TYPE:
      o.beginObject();
      for (const auto& [k, e] : v.Get<tinygltf::Value::Object>())
        if (writable(e)) {
          o.key(k);
          writeValue(o, e);
        }
      o.endObject();
      break;
    default: break;
  }
}
void extras(JsonOut& o, const tinygltf::Value& v) {
  if (!writable(v)) return;
  o.key("extras");
  writeValue(o, v);
}
// Empty number arrays are left out (tinygltf does so: glTF has no empty factor arrays).
// An extension with no JSON value is written as {} so that its name is kept (tinygltf #97).
void extensions(JsonOut& o, const tinygltf::ExtensionMap& m) {
  if (m.empty()) return;
  o.key("extensions");
  o.beginObject();
  for (const auto& [name, v] : m) {
    if (name.empty() && !writable(v)) continue;
    o.key(name);
    if (writable(v)) {
      writeValue(o, v);
    } else {
      o.beginObject();
      o.endObject();
    }
  }
  o.endObject();
}

template <class Info>
void textureInfo(JsonOut& o, std::string_view k, const Info& t) {
  if (t.index < 0) return;
  o.key(k);
  o.beginObject();
  o.member("index", t.index);
  if (t.texCoord != 0) o.member("texCoord", t.texCoord);
  if constexpr (std::is_same_v<Info, tinygltf::NormalTextureInfo>) {
    if (t.scale != 1.0) o.member("scale", t.scale);
  }
  if constexpr (std::is_same_v<Info, tinygltf::OcclusionTextureInfo>) {
    if (t.strength != 1.0) o.member("strength", t.strength);
  }
  extras(o, t.extras);
  extensions(o, t.extensions);
  o.endObject();
}

bool isDefaultPbr(const tinygltf::PbrMetallicRoughness& p) {
  return (p.baseColorFactor.empty() || p.baseColorFactor == std::vector<double>{1, 1, 1, 1}) && p.metallicFactor == 1.0 &&
         p.roughnessFactor == 1.0 && p.baseColorTexture.index < 0 && p.metallicRoughnessTexture.index < 0 &&
         p.extensions.empty() && !writable(p.extras);
}

void material(JsonOut& o, const tinygltf::Material& m) {
  o.beginObject();
  if (!m.name.empty()) o.member("name", m.name);
  if (!isDefaultPbr(m.pbrMetallicRoughness)) {
    const auto& p = m.pbrMetallicRoughness;
    o.key("pbrMetallicRoughness");
    o.beginObject();
    if (!p.baseColorFactor.empty() && p.baseColorFactor != std::vector<double>{1, 1, 1, 1}) o.array("baseColorFactor", p.baseColorFactor);
    if (p.metallicFactor != 1.0) o.member("metallicFactor", p.metallicFactor);
    if (p.roughnessFactor != 1.0) o.member("roughnessFactor", p.roughnessFactor);
    textureInfo(o, "baseColorTexture", p.baseColorTexture);
    textureInfo(o, "metallicRoughnessTexture", p.metallicRoughnessTexture);
    extensions(o, p.extensions);
    extras(o, p.extras);
    o.endObject();
  }
  textureInfo(o, "normalTexture", m.normalTexture);
  textureInfo(o, "occlusionTexture", m.occlusionTexture);
  textureInfo(o, "emissiveTexture", m.emissiveTexture);
  if (!m.emissiveFactor.empty() && m.emissiveFactor != std::vector<double>{0, 0, 0}) o.array("emissiveFactor", m.emissiveFactor);
  if (m.alphaMode != "OPAQUE") o.member("alphaMode", m.alphaMode);
  if (m.alphaCutoff != 0.5) o.member("alphaCutoff", m.alphaCutoff);
  if (m.doubleSided) o.member("doubleSided", true);
  extensions(o, m.extensions);
  extras(o, m.extras);
  o.endObject();
}

const char* accessorType(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "";
  }
}

void accessor(JsonOut& o, const tinygltf::Accessor& a) {
  o.beginObject();
  if (a.bufferView >= 0) o.member("bufferView", a.bufferView);
  if (a.byteOffset != 0) o.member("byteOffset", a.byteOffset);
  o.member("componentType", a.componentType);
  if (a.normalized) o.member("normalized", true);
  o.member("count", a.count);
  o.member("type", accessorType(a.type));
  // Bounds of integer components are integers (glTF 2.0 section 5.1.8: of the component type).
  bool real = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT || a.componentType == TINYGLTF_COMPONENT_TYPE_DOUBLE;
  auto bounds = [&](std::string_view k, const std::vector<double>& v) {
    if (v.empty()) return;
    o.key(k);
    o.beginArray();
    for (double x : v) {
      if (real)
        o.value(x);
      else
        o.value(static_cast<long long>(x));
    }
    o.endArray();
  };
  bounds("max", a.maxValues);
  bounds("min", a.minValues);
  if (a.sparse.isSparse) {
    o.key("sparse");
    o.beginObject();
    o.member("count", a.sparse.count);
    o.key("indices");
    o.beginObject();
    o.member("bufferView", a.sparse.indices.bufferView);
    o.member("byteOffset", a.sparse.indices.byteOffset);
    o.member("componentType", a.sparse.indices.componentType);
    o.endObject();
    o.key("values");
    o.beginObject();
    o.member("bufferView", a.sparse.values.bufferView);
    o.member("byteOffset", a.sparse.values.byteOffset);
    o.endObject();
    o.endObject();
  }
  if (!a.name.empty()) o.member("name", a.name);
  extras(o, a.extras);
  o.endObject();
}

void attributes(JsonOut& o, std::string_view k, const std::map<std::string, int>& m) {
  o.key(k);
  o.beginObject();
  for (const auto& [name, index] : m) o.member(name, index);
  o.endObject();
}

void mesh(JsonOut& o, const tinygltf::Mesh& m) {
  o.beginObject();
  if (!m.name.empty()) o.member("name", m.name);
  o.key("primitives");
  o.beginArray();
  for (const tinygltf::Primitive& p : m.primitives) {
    o.beginObject();
    attributes(o, "attributes", p.attributes);
    if (p.indices >= 0) o.member("indices", p.indices);
    if (p.material >= 0) o.member("material", p.material);
    o.member("mode", p.mode);
    if (!p.targets.empty()) {
      o.key("targets");
      o.beginArray();
      for (const auto& t : p.targets) {
        o.beginObject();
        for (const auto& [name, index] : t) o.member(name, index);
        o.endObject();
      }
      o.endArray();
    }
    extensions(o, p.extensions);
    extras(o, p.extras);
    o.endObject();
  }
  o.endArray();
  if (!m.weights.empty()) o.array("weights", m.weights);
  extensions(o, m.extensions);
  extras(o, m.extras);
  o.endObject();
}

void node(JsonOut& o, const tinygltf::Node& n) {
  o.beginObject();
  if (!n.name.empty()) o.member("name", n.name);
  if (n.camera >= 0) o.member("camera", n.camera);
  if (!n.children.empty()) o.array("children", n.children);
  if (n.skin >= 0) o.member("skin", n.skin);
  if (!n.matrix.empty()) o.array("matrix", n.matrix);
  if (n.mesh >= 0) o.member("mesh", n.mesh);
  if (!n.rotation.empty()) o.array("rotation", n.rotation);
  if (!n.scale.empty()) o.array("scale", n.scale);
  if (!n.translation.empty()) o.array("translation", n.translation);
  if (!n.weights.empty()) o.array("weights", n.weights);
  extensions(o, n.extensions);
  extras(o, n.extras);
  o.endObject();
}

void animation(JsonOut& o, const tinygltf::Animation& a) {
  o.beginObject();
  if (!a.name.empty()) o.member("name", a.name);
  o.key("channels");
  o.beginArray();
  for (const tinygltf::AnimationChannel& c : a.channels) {
    o.beginObject();
    o.member("sampler", c.sampler);
    o.key("target");
    o.beginObject();
    // KHR_animation_pointer channels name no node: their pointer says what they drive.
    if (c.target_node >= 0 && c.target_path != "pointer") o.member("node", c.target_node);
    o.member("path", c.target_path);
    extensions(o, c.target_extensions);
    o.endObject();
    extensions(o, c.extensions);
    extras(o, c.extras);
    o.endObject();
  }
  o.endArray();
  o.key("samplers");
  o.beginArray();
  for (const tinygltf::AnimationSampler& s : a.samplers) {
    o.beginObject();
    o.member("input", s.input);
    o.member("interpolation", s.interpolation);
    o.member("output", s.output);
    extras(o, s.extras);
    o.endObject();
  }
  o.endArray();
  extensions(o, a.extensions);
  extras(o, a.extras);
  o.endObject();
}

void camera(JsonOut& o, const tinygltf::Camera& c) {
  o.beginObject();
  if (!c.name.empty()) o.member("name", c.name);
  o.member("type", c.type);
  if (c.type == "perspective") {
    const auto& p = c.perspective;
    o.key("perspective");
    o.beginObject();
    if (p.aspectRatio > 0) o.member("aspectRatio", p.aspectRatio);
    if (p.yfov > 0) o.member("yfov", p.yfov);
    if (p.zfar > 0) o.member("zfar", p.zfar);
    o.member("znear", p.znear);
    extras(o, p.extras);
    o.endObject();
  } else if (c.type == "orthographic") {
    const auto& p = c.orthographic;
    o.key("orthographic");
    o.beginObject();
    o.member("xmag", p.xmag);
    o.member("ymag", p.ymag);
    o.member("zfar", p.zfar);
    o.member("znear", p.znear);
    extras(o, p.extras);
    o.endObject();
  }
  extensions(o, c.extensions);
  extras(o, c.extras);
  o.endObject();
}

void light(JsonOut& o, const tinygltf::Light& l) {
  o.beginObject();
  if (!l.name.empty()) o.member("name", l.name);
  if (!l.color.empty()) o.array("color", l.color);
  o.member("intensity", l.intensity);
  if (l.range > 0) o.member("range", l.range);
  o.member("type", l.type);
  if (l.type == "spot") {
    o.key("spot");
    o.beginObject();
    o.member("innerConeAngle", l.spot.innerConeAngle);
    o.member("outerConeAngle", l.spot.outerConeAngle);
    extensions(o, l.spot.extensions);
    extras(o, l.spot.extras);
    o.endObject();
  }
  extensions(o, l.extensions);
  extras(o, l.extras);
  o.endObject();
}

// A top-level list of the model ("nodes": [...]), left out when empty (the glTF 2.0 schema gives
// the root's arrays minItems 1).
template <class T, class Write>
void list(JsonOut& o, std::string_view k, const std::vector<T>& v, Write write) {
  if (v.empty()) return;
  o.key(k);
  o.beginArray();
  for (const T& x : v) write(x);
  o.endArray();
}

}  // namespace

std::string writeModelJson(const Builder& b, std::size_t bin_bytes, const std::string& data_uri) {
  const tinygltf::Model& m = b.model;
  std::string s;
  // About what the members take (measured on the corpus's largest files: 60-150 bytes per
  // accessor, view and node), so that the string seldom grows.
  s.reserve(4096 + 160 * (m.accessors.size() + m.bufferViews.size() + m.nodes.size() + m.meshes.size()));
  JsonOut o(s);
  o.beginObject();

  o.key("asset");
  o.beginObject();
  if (!m.asset.copyright.empty()) o.member("copyright", m.asset.copyright);
  if (!m.asset.generator.empty()) o.member("generator", m.asset.generator);
  o.member("version", m.asset.version.empty() ? std::string("2.0") : m.asset.version);
  if (m.asset.extras.IsObject() && !m.asset.extras.Keys().empty()) extras(o, m.asset.extras);
  extensions(o, m.asset.extensions);
  o.endObject();

  std::vector<std::string> used = m.extensionsUsed;
  if (!m.lights.empty() && std::find(used.begin(), used.end(), "KHR_lights_punctual") == used.end())
    used.push_back("KHR_lights_punctual");
  if (!used.empty()) o.array("extensionsUsed", used);
  if (!m.extensionsRequired.empty()) o.array("extensionsRequired", m.extensionsRequired);

  if (m.defaultScene >= 0) o.member("scene", m.defaultScene);
  list(o, "scenes", m.scenes, [&](const tinygltf::Scene& sc) {
    o.beginObject();
    if (!sc.name.empty()) o.member("name", sc.name);
    if (!sc.nodes.empty()) o.array("nodes", sc.nodes);
    extensions(o, sc.extensions);
    extras(o, sc.extras);
    o.endObject();
  });
  list(o, "nodes", m.nodes, [&](const auto& n) { node(o, n); });
  list(o, "meshes", m.meshes, [&](const auto& x) { mesh(o, x); });
  list(o, "materials", m.materials, [&](const auto& x) { material(o, x); });
  list(o, "textures", m.textures, [&](const tinygltf::Texture& t) {
    o.beginObject();
    if (!t.name.empty()) o.member("name", t.name);
    if (t.sampler >= 0) o.member("sampler", t.sampler);
    if (t.source >= 0) o.member("source", t.source);
    extensions(o, t.extensions);
    extras(o, t.extras);
    o.endObject();
  });
  list(o, "images", m.images, [&](const tinygltf::Image& im) {
    o.beginObject();
    if (!im.name.empty()) o.member("name", im.name);
    if (!im.uri.empty()) {
      o.member("uri", im.uri);
    } else {
      o.member("bufferView", im.bufferView);
      o.member("mimeType", im.mimeType);
    }
    extensions(o, im.extensions);
    extras(o, im.extras);
    o.endObject();
  });
  list(o, "samplers", m.samplers, [&](const tinygltf::Sampler& x) {
    o.beginObject();
    if (x.magFilter != -1) o.member("magFilter", x.magFilter);
    if (x.minFilter != -1) o.member("minFilter", x.minFilter);
    o.member("wrapS", x.wrapS);
    o.member("wrapT", x.wrapT);
    extras(o, x.extras);
    o.endObject();
  });
  list(o, "accessors", m.accessors, [&](const auto& a) { accessor(o, a); });
  if (!m.bufferViews.empty()) {
    // EXT_meshopt_compression's object of each re-encoded view (tinygltf's BufferView has no
    // extensions member, so meshoptCompress keeps them beside the model).
    std::vector<const Builder::MeshoptView*> ext(m.bufferViews.size(), nullptr);
    for (const auto& v : b.meshopt_views)
      if (v.view >= 0 && static_cast<std::size_t>(v.view) < ext.size()) ext[static_cast<std::size_t>(v.view)] = &v;
    o.key("bufferViews");
    o.beginArray();
    for (std::size_t i = 0; i < m.bufferViews.size(); ++i) {
      const tinygltf::BufferView& v = m.bufferViews[i];
      o.beginObject();
      if (!v.name.empty()) o.member("name", v.name);
      o.member("buffer", v.buffer);
      if (v.byteOffset > 0) o.member("byteOffset", v.byteOffset);
      o.member("byteLength", v.byteLength);
      if (v.byteStride >= 4) o.member("byteStride", v.byteStride);
      if (v.target == TINYGLTF_TARGET_ARRAY_BUFFER || v.target == TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER)
        o.member("target", v.target);
      if (const Builder::MeshoptView* e = ext[i]) {
        o.key("extensions");
        o.beginObject();
        o.key("EXT_meshopt_compression");
        o.beginObject();
        o.member("buffer", 0);
        o.member("byteOffset", e->byte_offset);
        o.member("byteLength", e->byte_length);
        o.member("byteStride", e->byte_stride);
        o.member("count", e->count);
        o.member("mode", e->mode);
        if (!e->filter.empty()) o.member("filter", e->filter);
        o.endObject();
        o.endObject();
      }
      extras(o, v.extras);
      o.endObject();
    }
    o.endArray();
  }
  if (!m.buffers.empty()) {
    // Buffer 0 is the BIN chunk (or, in a .gltf, `data_uri`); with --meshopt the last one is the
    // fallback buffer, which has no bytes of its own (EXT_meshopt_compression).
    o.key("buffers");
    o.beginArray();
    for (std::size_t i = 0; i < m.buffers.size(); ++i) {
      const tinygltf::Buffer& buf = m.buffers[i];
      o.beginObject();
      if (!buf.name.empty()) o.member("name", buf.name);
      bool fallback = b.opts.meshopt && i + 1 == m.buffers.size() && i > 0;
      if (fallback) {
        o.member("byteLength", b.fallback_bytes);
        o.key("extensions");
        o.beginObject();
        o.key("EXT_meshopt_compression");
        o.beginObject();
        o.member("fallback", true);
        o.endObject();
        o.endObject();
      } else if (i == 0 && bin_bytes) {
        o.member("byteLength", bin_bytes);
        if (!data_uri.empty()) o.member("uri", data_uri);
      } else {
        o.member("byteLength", buf.data.size());
        if (!buf.uri.empty()) o.member("uri", buf.uri);
      }
      extras(o, buf.extras);
      o.endObject();
    }
    o.endArray();
  }
  bool any_animation = false;
  for (const auto& a : m.animations) any_animation |= !a.channels.empty();
  if (any_animation) {
    o.key("animations");
    o.beginArray();
    for (const auto& a : m.animations)
      if (!a.channels.empty()) animation(o, a);
    o.endArray();
  }
  list(o, "cameras", m.cameras, [&](const auto& c) { camera(o, c); });
  list(o, "skins", m.skins, [&](const tinygltf::Skin& sk) {
    o.beginObject();
    if (!sk.name.empty()) o.member("name", sk.name);
    if (sk.inverseBindMatrices >= 0) o.member("inverseBindMatrices", sk.inverseBindMatrices);
    o.array("joints", sk.joints);
    if (sk.skeleton >= 0) o.member("skeleton", sk.skeleton);
    o.endObject();
  });
  if (!m.extensions.empty() || !m.lights.empty()) {
    o.key("extensions");
    o.beginObject();
    for (const auto& [name, v] : m.extensions) {
      if (name == "KHR_lights_punctual" && !m.lights.empty()) continue;  // written from m.lights below
      o.key(name);
      if (writable(v)) {
        writeValue(o, v);
      } else {
        o.beginObject();
        o.endObject();
      }
    }
    if (!m.lights.empty()) {
      o.key("KHR_lights_punctual");
      o.beginObject();
      o.key("lights");
      o.beginArray();
      for (const auto& l : m.lights) light(o, l);
      o.endArray();
      o.endObject();
    }
    o.endObject();
  }
  extras(o, m.extras);
  o.endObject();
  return s;
}

}  // namespace iface::gltf_detail
