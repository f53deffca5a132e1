// iface info FILE [--json]: counts of what a VRML97 file holds.
#include <cstdio>
#include <functional>
#include <set>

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
            "or Inline urls name are not, except that --inline reads the Inline files and counts them\n"
            "apart (\"inlined\"). A file and its 'iface fmt' output give the same counts.",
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
  // With --inline, the files that Inline nodes name (and the files they name) are counted too,
  // each file once, apart from the file's own counts.
  std::vector<const Scene*> inlined;
  std::set<const Scene*> seen;
  std::function<void(const Scene&)> gather = [&](const Scene& sc) {
    for (const auto& [node, sub] : sc.inlined)
      if (seen.insert(sub).second) {
        inlined.push_back(sub);
        gather(*sub);
      }
  };
  gather(*scene);
  SceneStats in;
  for (const Scene* sub : inlined) {
    SceneStats t = computeStats(*sub);
    in.nodes += t.nodes;
    in.coordinate_points += t.coordinate_points;
    in.faces += t.faces;
    in.route += t.route;
    for (const auto& [name, count] : t.nodes_by_type) in.nodes_by_type[name] += count;
  }
  if (args.has("--json")) {
    std::string j = statsToJson(s);
    if (po.load_inlines) {
      // The same object with one more key: "inlined": {files, nodes, ROUTE, coordinate_points, faces}.
      j.erase(j.rfind('}'));
      while (!j.empty() && (j.back() == '\n' || j.back() == ' ')) j.pop_back();
      j += ",\n  \"inlined\": {\"files\": " + std::to_string(inlined.size()) + ", \"nodes\": " + std::to_string(in.nodes) +
           ", \"ROUTE\": " + std::to_string(in.route) + ", \"coordinate_points\": " + std::to_string(in.coordinate_points) +
           ", \"faces\": " + std::to_string(in.faces) + "}\n}\n";
    }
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
  if (po.load_inlines) {
    std::printf("inlined files      %zu\n  nodes            %llu\n", inlined.size(), static_cast<unsigned long long>(in.nodes));
    for (const auto& [name, count] : in.nodes_by_type)
      std::printf("    %-22s %llu\n", name.c_str(), static_cast<unsigned long long>(count));
    std::printf("  ROUTE            %llu\n  coordinate points %llu\n  faces            %llu\n",
                static_cast<unsigned long long>(in.route), static_cast<unsigned long long>(in.coordinate_points),
                static_cast<unsigned long long>(in.faces));
  }
  return kExitOk;
}

}  // namespace iface::cli
