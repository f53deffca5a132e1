#include "exporters/gltf/sound.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>

namespace iface {

namespace {

std::uint32_t readU32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);  // GLB is little-endian (glTF 2.0 section 4.4), as is x86
  return v;
}
void writeU32(std::string& b, std::uint32_t v) { b.append(reinterpret_cast<const char*>(&v), 4); }

void addExtras(nlohmann::json& j, const std::string& uri, double duration) {
  nlohmann::json sound = {{"uri", uri}, {"mimeType", "audio/wav"}, {"start", 0}, {"duration", duration}};
  if (j.contains("animations") && j["animations"].is_array() && !j["animations"].empty()) {
    for (auto& a : j["animations"]) a["extras"]["sound"] = sound;
  } else if (j.contains("scenes") && j["scenes"].is_array()) {
    for (auto& s : j["scenes"]) s["extras"]["sound"] = sound;
  }
}

}  // namespace

bool addGltfSoundtrack(std::string& bytes, const std::string& uri, double duration, DiagnosticSink& sink) {
  // GLB (glTF 2.0 section 4.4): a 12-byte header (magic "glTF", version, length), a JSON chunk,
  // then an optional BIN chunk; chunks are 4-byte aligned.
  if (bytes.size() >= 20 && bytes.compare(0, 4, "glTF") == 0) {
    std::uint32_t json_len = readU32(bytes, 12);
    if (readU32(bytes, 16) != 0x4E4F534Au || 20 + std::size_t{json_len} > bytes.size()) {
      sink.error({}, "bake: the .glb has no JSON chunk to add the sound to");
      return false;
    }
    nlohmann::json j = nlohmann::json::parse(bytes.substr(20, json_len), nullptr, false);
    if (j.is_discarded()) {
      sink.error({}, "bake: the .glb's JSON chunk does not parse");
      return false;
    }
    addExtras(j, uri, duration);
    std::string text = j.dump();
    while (text.size() % 4) text += ' ';  // JSON chunks pad with spaces
    std::string rest = bytes.substr(20 + json_len);
    std::string out = "glTF";
    writeU32(out, 2);
    writeU32(out, static_cast<std::uint32_t>(12 + 8 + text.size() + rest.size()));
    writeU32(out, static_cast<std::uint32_t>(text.size()));
    writeU32(out, 0x4E4F534Au);  // "JSON"
    out += text;
    out += rest;
    bytes = std::move(out);
    return true;
  }
  nlohmann::json j = nlohmann::json::parse(bytes, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    sink.error({}, "bake: the glTF JSON does not parse");
    return false;
  }
  addExtras(j, uri, duration);
  bytes = j.dump(2) + "\n";
  return true;
}

}  // namespace iface
