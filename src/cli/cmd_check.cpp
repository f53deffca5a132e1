// iface check FILE...: validates VRML97 files.
#include <cstdio>

#include "cli/commands.h"
#include "cli/common.h"
#include "iface/scene/resources.h"

namespace iface::cli {

namespace {

// Reads every texture and sound a scene names (its own nodes, PROTO bodies and the files it
// pulled in), through the parse's resolver: a url that leaves --root, names a FIFO or a device,
// or is over the cap is an error at the url; a file that is not there is a warning.
void checkResources(const Scene& scene, Resolver& resolver, DiagnosticSink& sink) {
  auto visit = [&](Node* n) {
    if (!n->type->builtin) return;
    const std::string& t = n->type->name;
    if (t == "AudioClip") {
      fetchAudioClip(*n, resolver, sink);
    } else if (t == "ImageTexture" || t == "MovieTexture") {
      UrlFieldRequest req;
      req.kind = ResourceKind::kTexture;
      std::size_t errors = sink.errorCount();
      std::string why;
      if (!fetchUrlField(*n, req, resolver, sink, &why) && sink.errorCount() == errors &&
          !n->value("url").strings().empty())
        sink.warning(n->loc, t + ": no url could be read (" + why + ")");
    }
  };
  forEachNode(scene.root, true, visit);
  for (const auto& ext : scene.externals) forEachNode(ext->root, true, visit);
}

}  // namespace

int runCheck(int argc, char** argv) {
  std::vector<OptionSpec> opts = vrmlInputOptions();
  opts.push_back({"--quiet", "-q", false, false, "", "print errors only, not warnings"});
  opts.push_back({"--resources", "", false, false, "",
                  "also read every texture and sound file the scene names (under the same --root and --max-size)"});
  Args args("check", "FILE...",
            "Reads each VRML97 file (.wrl, .wrl.gz, .wrz) and reports every problem as\n"
            "FILE:LINE:COL: error: MESSAGE (or warning:) on stderr.\n"
            "Exit status: 0 when every file is valid (warnings allowed), 1 when any file has an\n"
            "error, 2 on a usage error.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().empty()) return args.usageError("no input file");
  ParseOptions po;
  if (!parseOptionsFrom(args, po)) return kExitUsage;
  bool any_error = false;
  for (const std::string& file : args.positionals()) {
    DiagnosticSink sink;
    auto scene = parseVrmlFile(file, po, sink);
    if (args.has("--resources")) checkResources(*scene, *po.resolver, sink);
    printDiagnostics(sink, args.has("--quiet"));
    if (sink.hasErrors()) any_error = true;
  }
  return any_error ? kExitError : kExitOk;
}

}  // namespace iface::cli
