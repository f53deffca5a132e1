#include "cli/common.h"

#include <unistd.h>

#include <cstdio>
#include <map>

#include "iface/base/file_io.h"

namespace iface::cli {

std::vector<OptionSpec> vrmlInputOptions() {
  return {
      {"--root", "", true, false, "DIR", "confine every url to this directory tree (for untrusted input)"},
      {"--inline", "", false, false, "", "also read the local files that Inline nodes name"},
      {"--no-externproto", "", false, false, "", "do not read EXTERNPROTO files (check declarations only)"},
      {"--max-size", "", true, false, "BYTES", "cap on input size, also after gzip inflation (default 1 GiB)"},
      {"--max-depth", "", true, false, "LEVELS", "cap on how deeply nodes and PROTOs nest (default 512)"},
      {"--max-nodes", "", true, false, "NODES", "cap on the nodes one file may create (default 5000000)"},
  };
}

bool parseOptionsFrom(const Args& args, ParseOptions& out) {
  out.load_inlines = args.has("--inline");
  out.resolve_externprotos = !args.has("--no-externproto");
  if (args.has("--max-size")) {
    auto v = parseCount(args.get("--max-size"));
    if (!v || *v == 0) {
      args.usageError("--max-size needs a positive number of bytes");
      return false;
    }
    out.max_input_bytes = static_cast<std::size_t>(*v);
  }
  // Every file the scene names (Inline, EXTERNPROTO, textures, sounds) is read through this one
  // resolver: the root and the cap hold for all of them.
  ResolverOptions ro;
  ro.root = args.get("--root");
  ro.max_bytes = out.max_input_bytes;
  out.resolver = std::make_shared<FileResolver>(std::move(ro));
  if (args.has("--max-depth")) {
    // Each level is parser stack (about a kilobyte): beyond 20,000 the stack itself would be
    // the limit.
    auto v = parseCount(args.get("--max-depth"));
    if (!v || *v == 0 || *v > 20000) {
      args.usageError("--max-depth needs a number of levels from 1 to 20000");
      return false;
    }
    out.max_nesting_depth = static_cast<std::uint32_t>(*v);
  }
  if (args.has("--max-nodes")) {
    auto v = parseCount(args.get("--max-nodes"));
    if (!v || *v == 0) {
      args.usageError("--max-nodes needs a positive number of nodes");
      return false;
    }
    out.max_nodes = static_cast<std::size_t>(*v);
  }
  return true;
}

OptionSpec strictOption() {
  return {"--strict", "", false, false, "", "refuse files with unknown node types or fields, as 'iface check' does "
                                            "(default: skip them with a warning)"};
}

OptionSpec lenientOption() {
  return {"--lenient", "", false, false, "", "skip unknown node types, unknown fields and wrong-typed values with a "
                                             "warning instead of refusing the file"};
}

void lenientFrom(const Args& args, bool lenient_by_default, ParseOptions& out) {
  out.lenient = lenient_by_default ? !args.has("--strict") : args.has("--lenient");
  // VRML 1.0 files are read by these verbs too (fmt upgrades them); --strict refuses them as
  // `check` does.
  out.read_vrml1 = lenient_by_default ? !args.has("--strict") : true;
}

std::string droppedSummary(const std::vector<DroppedItem>& dropped) {
  if (dropped.empty()) return "";
  std::map<std::string, std::size_t> node_types;
  std::size_t nodes = 0, fields = 0, values = 0, routes = 0;
  for (const DroppedItem& d : dropped) {
    switch (d.kind) {
      case DroppedItem::Kind::kNode:
        ++nodes;
        ++node_types[d.name];
        break;
      case DroppedItem::Kind::kField: ++fields; break;
      case DroppedItem::Kind::kValue: ++values; break;
      case DroppedItem::Kind::kRoute: ++routes; break;
      case DroppedItem::Kind::kStatement: break;
    }
  }
  auto count = [](std::size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
  };
  std::string out;
  auto add = [&](const std::string& part) { out += (out.empty() ? "" : ", ") + part; };
  if (nodes) {
    std::string types;
    for (const auto& [t, c] : node_types) types += (types.empty() ? "" : " ") + t + " x" + std::to_string(c);
    add(count(nodes, "node", "nodes") + " (" + types + ")");
  }
  if (fields) add(count(fields, "unknown field", "unknown fields"));
  if (values) add(count(values, "wrong-typed value", "wrong-typed values"));
  if (routes) add(count(routes, "ROUTE", "ROUTEs"));
  return "skipped: " + out;
}

void printDiagnostics(const DiagnosticSink& sink, bool quiet_warnings) {
  for (const Diagnostic& d : sink.diagnostics()) {
    if (quiet_warnings && d.severity != Severity::kError) continue;
    std::fprintf(stderr, "%s\n", formatDiagnostic(d).c_str());
  }
}

bool writeOutput(const std::string& path, const std::string& text, const std::string& verb) {
  return writeOutput(path, std::vector<std::string_view>{text}, verb);
}

bool writeOutput(const std::string& path, const std::vector<std::string_view>& pieces, const std::string& verb) {
  if (path.empty() || path == "-") {
    for (std::string_view p : pieces) std::fwrite(p.data(), 1, p.size(), stdout);
    std::fflush(stdout);
    return true;
  }
  if (Result<void> written = writeFile(path, pieces); !written) {
    std::fprintf(stderr, "iface %s: error: %s\n", verb.c_str(), written.error().c_str());
    return false;
  }
  return true;
}

Progress::Progress(std::string verb, std::string what, std::size_t total)
    : verb_(std::move(verb)), what_(std::move(what)), total_(total), tty_(isatty(2) != 0) {}

Progress::~Progress() {
  if (shown_) std::fprintf(stderr, "\n");
}

void Progress::step(std::size_t done, const std::string& detail) {
  if (!tty_) return;
  shown_ = true;
  std::fprintf(stderr, "\r\033[Kiface %s: %s %zu/%zu %s", verb_.c_str(), what_.c_str(), done, total_, detail.c_str());
  std::fflush(stderr);
}

std::unique_ptr<Scene> loadScene(const std::string& path, const ParseOptions& po) {
  DiagnosticSink sink;
  auto scene = parseVrmlFile(path, po, sink);
  printDiagnostics(sink);
  if (sink.hasErrors()) return nullptr;
  return scene;
}

}  // namespace iface::cli
