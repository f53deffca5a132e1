#include "cli/common.h"

#include <unistd.h>

#include <cstdio>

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
  out.root_dir = args.get("--root");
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

void printDiagnostics(const DiagnosticSink& sink, bool quiet_warnings) {
  for (const Diagnostic& d : sink.diagnostics()) {
    if (quiet_warnings && d.severity != Severity::kError) continue;
    std::fprintf(stderr, "%s\n", formatDiagnostic(d).c_str());
  }
}

bool writeOutput(const std::string& path, const std::string& text, const std::string& verb) {
  if (path.empty() || path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    return true;
  }
  std::string err = writeFile(path, text);
  if (!err.empty()) {
    std::fprintf(stderr, "iface %s: error: %s\n", verb.c_str(), err.c_str());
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
