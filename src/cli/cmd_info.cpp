// iface info FILE [--json]: counts of what a VRML97 file holds.
#include <cstdio>

#include "cli/commands.h"
#include "cli/common.h"
#include "iface/scene/stats.h"

namespace iface::cli {

int runInfo(int argc, char** argv) {
  std::vector<OptionSpec> opts = vrmlInputOptions();
  opts.push_back({"--json", "", false, false, "", "print the counts as JSON"});
  Args args("info", "FILE [--json]",
            "Counts what FILE holds: nodes by type, DEF names, USE references, PROTO and EXTERNPROTO\n"
            "declarations, ROUTEs, Script nodes, Coordinate points and IndexedFaceSet faces.\n"
            "Nodes inside PROTO bodies and PROTO default values are counted; files that EXTERNPROTO\n"
            "or Inline urls name are not. A file and its 'iface fmt' output give the same counts.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().size() != 1) return args.usageError("expected exactly one input file");
  ParseOptions po;
  if (!parseOptionsFrom(args, po)) return kExitUsage;
  DiagnosticSink sink;
  auto scene = parseVrmlFile(args.positionals()[0], po, sink);
  printDiagnostics(sink);
  if (sink.hasErrors()) return kExitError;
  SceneStats s = computeStats(*scene);
  if (args.has("--json")) {
    std::string j = statsToJson(s);
    std::fwrite(j.data(), 1, j.size(), stdout);
    return kExitOk;
  }
  std::printf("nodes              %llu\n", static_cast<unsigned long long>(s.nodes));
  for (const auto& [name, count] : s.nodes_by_type)
    std::printf("  %-24s %llu\n", name.c_str(), static_cast<unsigned long long>(count));
  std::printf("DEF                %llu\nUSE                %llu\nPROTO              %llu\nEXTERNPROTO        %llu\n"
              "ROUTE              %llu\nScript             %llu\ncoordinate points  %llu\nfaces              %llu\n",
              static_cast<unsigned long long>(s.def), static_cast<unsigned long long>(s.use),
              static_cast<unsigned long long>(s.proto), static_cast<unsigned long long>(s.externproto),
              static_cast<unsigned long long>(s.route), static_cast<unsigned long long>(s.script),
              static_cast<unsigned long long>(s.coordinate_points), static_cast<unsigned long long>(s.faces));
  return kExitOk;
}

}  // namespace iface::cli
