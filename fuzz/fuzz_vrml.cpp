// libFuzzer target over the VRML97 lexer and parser, its lenient mode and the VRML 1.0 reader (and
// the writer on what parses cleanly):
// whatever the bytes, no crash, no hang, no unbounded memory; a clean parse must round-trip.
//
// Url resolution is fuzzed too, through an in-memory resolver: the input is split into files at
// lines that start with "#FILE NAME" (a VRML comment, so a plain .wrl seed is a one-file input).
// The first part is fuzz/main.wrl, each later part fuzz/NAME; the resolver's root is fuzz/, so
// Inline and EXTERNPROTO urls, "..", absolute paths, file: urls, gzip members, cycles and the
// file depth limit all get exercised without touching the file system.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

#include "exporters/vrml/writer.h"
#include "iface/base/resolver.h"
#include "iface/scene/scene_compare.h"
#include "parsers/vrml97/parser.h"

namespace {

constexpr std::string_view kFileMark = "#FILE ";

// Splits the input into the main file and named files; returns the main file's text.
std::string_view splitFiles(std::string_view input, iface::MemoryResolver& files) {
  std::string_view main_text;
  std::string name = "fuzz/main.wrl";
  std::size_t start = 0;
  bool first = true;
  auto flush = [&](std::size_t end) {
    std::string_view part = input.substr(start, end - start);
    if (first) main_text = part;
    else files.add(name, std::string(part));
    first = false;
  };
  std::size_t pos = 0;
  while (pos <= input.size()) {
    bool at_line_start = pos == 0 || input[pos - 1] == '\n';
    if (at_line_start && input.substr(pos, kFileMark.size()) == kFileMark) {
      flush(pos);
      std::size_t eol = input.find('\n', pos);
      if (eol == std::string_view::npos) eol = input.size();
      name = "fuzz/" + std::string(input.substr(pos + kFileMark.size(), eol - pos - kFileMark.size()));
      start = eol < input.size() ? eol + 1 : eol;
      pos = start;
      continue;
    }
    std::size_t nl = input.find('\n', pos);
    if (nl == std::string_view::npos) break;
    pos = nl + 1;
  }
  flush(input.size());
  return main_text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  iface::ResolverOptions ro;
  ro.root = "fuzz";
  ro.max_bytes = 1 << 20;  // bytes: 1 MiB per file, inflated
  auto files = std::make_shared<iface::MemoryResolver>(ro);
  std::string_view text = splitFiles(input, *files);
  iface::ParseOptions opts;
  opts.resolver = files;
  opts.load_inlines = true;
  opts.max_nodes = 100000;
  opts.max_nesting_depth = 200;
  opts.max_file_depth = 8;
  {
    // The lenient reader (and the VRML 1.0 reader, for text with its header): whatever it keeps
    // must be written as strict VRML97. The strict re-read takes the written text alone (no
    // resolver): the files it names were read leniently too.
    iface::ParseOptions lo = opts;
    lo.lenient = true;
    lo.read_vrml1 = true;
    iface::DiagnosticSink lsink;
    auto lenient = iface::parseVrml(text, "fuzz/main.wrl", lo, lsink);
    if (!lsink.hasErrors()) {
      iface::ParseOptions so = opts;
      so.resolver = nullptr;
      so.load_inlines = false;
      iface::DiagnosticSink strict;
      iface::parseVrml(iface::writeVrml(*lenient), "fuzz/main.wrl", so, strict);
      if (strict.hasErrors()) std::abort();  // a lenient read kept something invalid
    }
  }
  iface::DiagnosticSink sink;
  auto scene = iface::parseVrml(text, "fuzz/main.wrl", opts, sink);
  if (sink.hasErrors()) return 0;
  std::string out = iface::writeVrml(*scene);
  iface::DiagnosticSink sink2;
  auto again = iface::parseVrml(out, "fuzz/main.wrl", opts, sink2);
  if (sink2.hasErrors()) std::abort();            // the writer produced invalid VRML
  std::string why;
  if (!iface::scenesEqual(*scene, *again, &why)) std::abort();  // not lossless
  if (iface::writeVrml(*again) != out) std::abort();  // not idempotent
  return 0;
}
