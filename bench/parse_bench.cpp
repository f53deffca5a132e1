// Parser benchmark (issue: VRML97 foundation, performance): parse throughput and peak memory on
// the largest corpus file and on a generated 200,000-vertex IndexedFaceSet, as ratios to a bare
// loop that only scans the same bytes' numbers with std::from_chars, measured in the same run.
//
// usage: parse_bench [--runs N] [--json] [--shared DIR] [--write-big FILE]
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_support.h"
#include "iface/base/file_io.h"
#include "parsers/vrml97/parser.h"

namespace {

using namespace iface;

// The baseline: find each number and convert it, nothing else (no structure, no storage).
double scanNumbers(const std::string& text) {
  const char* p = text.data();
  const char* end = p + text.size();
  double sum = 0;
  while (p < end) {
    char c = *p;
    if ((c >= '0' && c <= '9') || c == '-' || c == '.') {
      float v = 0;
      auto r = std::from_chars(p, end, v);
      if (r.ec == std::errc()) {
        sum += v;
        p = r.ptr;
        continue;
      }
    }
    ++p;
  }
  return sum;
}

struct Row {
  std::string name;
  std::size_t bytes = 0;
  double parse_s = 0, scan_s = 0;
  std::size_t peak_heap = 0;  // heap bytes held at the peak of the parse, input buffer excluded
};

Row measure(const std::string& name, const std::string& text, int runs) {
  Row r;
  r.name = name;
  r.bytes = text.size();
  volatile double sink = 0;
  ParseOptions opts;
  opts.resolve_externprotos = false;
  // Alternate the two so that machine noise hits both alike; keep the best of each.
  r.parse_s = 1e300;
  r.scan_s = 1e300;
  for (int i = 0; i < runs; ++i) {
    r.scan_s = std::min(r.scan_s, bench::bestOf(1, [&] { sink = sink + scanNumbers(text); }));
    r.parse_s = std::min(r.parse_s, bench::bestOf(1, [&] {
      DiagnosticSink diags;
      auto scene = parseVrml(text, name, opts, diags);
      if (diags.hasErrors()) std::fprintf(stderr, "%s: parse errors\n", name.c_str());
    }));
  }
  std::size_t before = bench::heapLive();
  bench::resetHeapPeak();
  {
    DiagnosticSink diags;
    auto scene = parseVrml(text, name, opts, diags);
    r.peak_heap = bench::heapPeak() - before;
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 7;
  bool json = false;
  std::string shared = std::string(IFACE_SOURCE_DIR) + "/../shared";
  std::string write_big;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) runs = std::atoi(argv[++i]);
    else if (a == "--json") json = true;
    else if (a == "--shared" && i + 1 < argc) shared = argv[++i];
    else if (a == "--write-big" && i + 1 < argc) write_big = argv[++i];
    else if (a == "--help" || a == "-h") {
      std::printf("usage: parse_bench [--runs N] [--json] [--shared DIR] [--write-big FILE]\n"
                  "Parse throughput and peak memory of the VRML97 reader against a bare std::from_chars\n"
                  "number scan of the same bytes. --write-big writes the generated 200,000-vertex file.\n");
      return 0;
    } else {
      std::fprintf(stderr, "parse_bench: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  std::string big = bench::makeBigIndexedFaceSet(200000);
  if (!write_big.empty()) {
    if (Result<void> saved = writeFile(write_big, big); !saved) {
      std::fprintf(stderr, "%s\n", saved.error().c_str());
      return 1;
    }
    std::printf("wrote %s (%zu bytes)\n", write_big.c_str(), big.size());
    return 0;
  }
  std::vector<Row> rows;
  rows.push_back(measure("generated-ifs-200k.wrl", big, runs));
  std::string kicad = shared + "/corpus/kicad-packages3d/Transistor_Power_Module.3dshapes/ST_ACEPACK-2-CIB.wrl";
  if (std::filesystem::exists(kicad)) {
    Result<std::string> text = readFile(kicad);
    if (text.ok()) rows.push_back(measure("ST_ACEPACK-2-CIB.wrl", *text, runs));
  } else {
    std::fprintf(stderr, "parse_bench: %s absent; only the generated file is measured\n", kicad.c_str());
  }
  if (json) {
    std::printf("[\n");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      std::printf("  {\"file\": \"%s\", \"bytes\": %zu, \"parse_s\": %.6f, \"scan_s\": %.6f, \"parse_MBps\": %.1f, "
                  "\"time_ratio_to_scan\": %.3f, \"peak_heap_bytes\": %zu, \"peak_ratio_to_file\": %.3f}%s\n",
                  r.name.c_str(), r.bytes, r.parse_s, r.scan_s, r.bytes / r.parse_s / 1e6, r.parse_s / r.scan_s,
                  r.peak_heap, static_cast<double>(r.peak_heap + r.bytes) / r.bytes, i + 1 < rows.size() ? "," : "");
    }
    std::printf("]\n");
    return 0;
  }
  std::printf("%-26s %10s %10s %10s %9s %12s %14s\n", "file", "MB", "parse s", "scan s", "MB/s", "parse/scan",
              "peak/filesize");
  for (const Row& r : rows)
    std::printf("%-26s %10.2f %10.4f %10.4f %9.1f %12.2f %14.2f\n", r.name.c_str(), r.bytes / 1e6, r.parse_s, r.scan_s,
                r.bytes / r.parse_s / 1e6, r.parse_s / r.scan_s, static_cast<double>(r.peak_heap + r.bytes) / r.bytes);
  std::printf("(peak = input buffer + heap held by the parse at its peak; targets: >= 150 MB/s, parse/scan <= 2, "
              "peak/filesize <= 2)\nmax RSS of this process: %.1f MB\n",
              bench::maxRss() / 1e6);
  return 0;
}
