// Built with nothing but `pkg-config --cflags --libs interface` (tests/consumer/run.sh): parses a
// VRML97 text with one error and checks that the error comes back with its position.
#include <cstdio>
#include <string>

#include "iface/base/version.h"
#include "parsers/vrml97/parser.h"

int main() {
  // Line 2, column 12: a number where SFColor's second component belongs.
  const std::string text = "#VRML V2.0 utf8\nMaterial { diffuseColor 1 TRUE 0 }\n";
  iface::DiagnosticSink sink;
  iface::ParseOptions options;
  auto scene = iface::parseVrml(text, "bad.wrl", options, sink);
  if (!scene || !sink.hasErrors()) {
    std::fprintf(stderr, "pc_check: the error was not reported\n");
    return 1;
  }
  const iface::Diagnostic& d = sink.diagnostics()[0];
  std::string where = iface::fileName(d.loc.file) + ":" + std::to_string(d.loc.line) + ":" + std::to_string(d.loc.col);
  std::printf("pc_check: InterFace %s: %s\n", iface::kVersionString, iface::formatDiagnostic(d).c_str());
  return where == "bad.wrl:2:27" ? 0 : 1;
}
