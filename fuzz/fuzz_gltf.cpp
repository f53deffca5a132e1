// libFuzzer target over the parse -> glTF export pipeline: VRML97 bytes that parse cleanly are
// exported as .glb (PROTOs expanded, geometry tessellated); the exporter must not crash or throw.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "exporters/gltf/gltf.h"
#include "parsers/vrml97/parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace iface;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  ParseOptions po;
  po.resolve_externprotos = false;  // never touch the file system from the fuzzer
  po.max_nodes = 100000;
  po.max_nesting_depth = 200;
  DiagnosticSink sink;
  auto scene = parseVrml(text, "fuzz.wrl", po, sink);
  if (sink.hasErrors()) return 0;
  GltfOptions go;
  go.segments = 8;
  std::string out;
  GltfReport report;
  DiagnosticSink esink;
  sceneToGltf(*scene, go, out, &report, esink);
  return 0;
}
