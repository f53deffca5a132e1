// libFuzzer target over the VRML97 lexer and parser, its lenient mode and the VRML 1.0 reader (and
// the writer on what parses cleanly):
// whatever the bytes, no crash, no hang, no unbounded memory; a clean parse must round-trip.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "exporters/vrml/writer.h"
#include "iface/scene/scene_compare.h"
#include "parsers/vrml97/parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  iface::ParseOptions opts;
  opts.resolve_externprotos = false;  // never touch the file system from the fuzzer
  opts.max_nodes = 100000;
  opts.max_nesting_depth = 200;
  {
    // The lenient reader (and the VRML 1.0 reader, for text with its header): whatever it keeps
    // must be written as strict VRML97.
    iface::ParseOptions lo = opts;
    lo.lenient = true;
    lo.read_vrml1 = true;
    iface::DiagnosticSink lsink;
    auto lenient = iface::parseVrml(text, "fuzz.wrl", lo, lsink);
    if (!lsink.hasErrors()) {
      iface::DiagnosticSink strict;
      iface::parseVrml(iface::writeVrml(*lenient), "fuzz.wrl", opts, strict);
      if (strict.hasErrors()) std::abort();  // a lenient read kept something invalid
    }
  }
  iface::DiagnosticSink sink;
  auto scene = iface::parseVrml(text, "fuzz.wrl", opts, sink);
  if (sink.hasErrors()) return 0;
  std::string out = iface::writeVrml(*scene);
  iface::DiagnosticSink sink2;
  auto again = iface::parseVrml(out, "fuzz.wrl", opts, sink2);
  if (sink2.hasErrors()) std::abort();            // the writer produced invalid VRML
  std::string why;
  if (!iface::scenesEqual(*scene, *again, &why)) std::abort();  // not lossless
  if (iface::writeVrml(*again) != out) std::abort();  // not idempotent
  return 0;
}
