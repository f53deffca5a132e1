// libFuzzer target over the parse -> render pipeline: VRML97 bytes that parse cleanly are drawn
// by the preview rasterizer into a small picture (no textures are read: no base directory).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "iface/render/render.h"
#include "parsers/vrml97/parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace iface;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  ParseOptions po;
  po.resolve_externprotos = false;
  po.max_nodes = 100000;
  po.max_nesting_depth = 200;
  DiagnosticSink sink;
  auto scene = parseVrml(text, "fuzz.wrl", po, sink);
  if (sink.hasErrors()) return 0;
  RenderOptions ro;
  ro.width = 48;
  ro.height = 48;
  ro.supersample = 1;
  ro.base_dir = "/nonexistent/fuzz";  // texture urls resolve nowhere: the fuzzer reads no files
  DiagnosticSink rsink;
  renderScene(*scene, ro, rsink);
  return 0;
}
