// iface fmt FILE [-o OUT]: the canonical VRML97 text of a file.
#include <cstdio>

#include "cli/commands.h"
#include "cli/common.h"
#include "exporters/vrml/writer.h"
#include "iface/base/file_io.h"

namespace iface::cli {

int runFmt(int argc, char** argv) {
  std::vector<OptionSpec> opts = vrmlInputOptions();
  opts.push_back({"--output", "-o", true, false, "OUT", "write here instead of stdout (OUT ending in .gz is gzip-compressed)"});
  opts.push_back({"--no-comments", "", false, false, "", "leave comments out"});
  opts.push_back(lenientOption());
  Args args("fmt", "FILE [-o OUT]",
            "Writes the canonical VRML97 text of FILE: two-space indentation, one field per line,\n"
            "numbers in their shortest exact form, DEF/USE, PROTOs, ROUTEs and comments kept.\n"
            "Formatting is idempotent: formatting the output again changes nothing.\n"
            "Nothing is written when the file has errors (exit 1). With --lenient, nodes of unknown type,\n"
            "unknown fields and wrong-typed values are left out of the output with a warning each.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().size() != 1) return args.usageError("expected exactly one input file");
  ParseOptions po;
  if (!parseOptionsFrom(args, po)) return kExitUsage;
  lenientFrom(args, false, po);
  DiagnosticSink sink;
  auto scene = parseVrmlFile(args.positionals()[0], po, sink);
  printDiagnostics(sink);
  if (sink.hasErrors()) return kExitError;
  WriteOptions wo;
  wo.comments = !args.has("--no-comments");
  std::string text = writeVrml(*scene, wo);
  std::string out = args.get("--output");
  if (out.size() > 3 && out.compare(out.size() - 3, 3, ".gz") == 0) text = gzipCompress(text);
  return writeOutput(out, text, "fmt") ? kExitOk : kExitError;
}

}  // namespace iface::cli
