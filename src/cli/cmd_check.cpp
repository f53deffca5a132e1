// iface check FILE...: validates VRML97 files.
#include <cstdio>

#include "cli/commands.h"
#include "cli/common.h"

namespace iface::cli {

int runCheck(int argc, char** argv) {
  std::vector<OptionSpec> opts = vrmlInputOptions();
  opts.push_back({"--quiet", "-q", false, false, "", "print errors only, not warnings"});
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
    printDiagnostics(sink, args.has("--quiet"));
    if (sink.hasErrors()) any_error = true;
  }
  return any_error ? kExitError : kExitOk;
}

}  // namespace iface::cli
