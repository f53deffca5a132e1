// iface convert IN.wrl -o OUT.glb|OUT.gltf: a VRML97 scene as glTF 2.0.
#include <cstdio>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/gltf_common.h"

namespace iface::cli {

namespace {
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

std::vector<OptionSpec> gltfOutputOptions() {
  return {{"--output", "-o", true, false, "OUT", "the .glb (binary) or .gltf (JSON with embedded data) to write"},
          {"--draco", "", false, false, "", "compress base meshes with Draco (KHR_draco_mesh_compression)"},
          {"--meshopt", "", false, false, "", "compress everything with meshoptimizer (EXT_meshopt_compression, "
                                              "KHR_mesh_quantization)"},
          {"--max-expanded", "", true, false, "NODES", "cap on the nodes exported with every USE expanded (default "
                                                       "1000000)"},
          {"--quiet", "-q", false, false, "", "do not print warnings"}};
}

bool gltfOptionsFrom(const Args& args, GltfOptions& o) {
  std::string out = args.get("--output");
  if (out.empty()) {
    args.usageError("-o OUT.glb or OUT.gltf is required");
    return false;
  }
  if (endsWith(out, ".glb")) o.binary = true;
  else if (endsWith(out, ".gltf")) o.binary = false;
  else {
    args.usageError("the output must end in .glb or .gltf");
    return false;
  }
  if (args.has("--max-expanded")) {
    auto n = parseCount(args.get("--max-expanded"));
    if (!n || *n < 1) {
      args.usageError("--max-expanded needs a positive number of nodes");
      return false;
    }
    o.max_expanded_nodes = static_cast<std::size_t>(*n);
  }
  o.draco = args.has("--draco");
  o.meshopt = args.has("--meshopt");
  if (o.draco && o.meshopt) {
    args.usageError("choose --draco or --meshopt, not both");
    return false;
  }
  return true;
}

void printGltfReport(const GltfReport& r, const std::string& out, const std::string& verb) {
  std::fprintf(stderr, "iface %s: %zu nodes, %zu meshes, %zu materials, %zu textures", verb.c_str(), r.nodes, r.meshes,
               r.materials, r.textures);
  if (r.morph_targets) std::fprintf(stderr, ", %zu morph targets (%zu sparse)", r.morph_targets, r.sparse_targets);
  if (r.animations) std::fprintf(stderr, ", %zu animation channels", r.channels);
  if (r.frames) std::fprintf(stderr, " (weights: %zu frames -> %zu keys)", r.frames, r.keys_after);
  std::fprintf(stderr, " -> %s (%zu bytes)\n", out.c_str(), r.bytes);
  if (!r.not_carried.empty()) {
    std::fprintf(stderr, "not carried into glTF:");
    for (const auto& [type, count] : r.not_carried) std::fprintf(stderr, " %s x%zu", type.c_str(), count);
    std::fprintf(stderr, "\n");
  }
}

int runConvert(int argc, char** argv) {
  std::vector<OptionSpec> opts = vrmlInputOptions();
  for (const OptionSpec& o : gltfOutputOptions()) opts.push_back(o);
  Args args("convert", "IN.wrl -o OUT.glb|OUT.gltf [--draco | --meshopt]",
            "Converts a VRML97 scene to glTF 2.0: IndexedFaceSet in full (any polygons, creases, colours,\n"
            "texture coordinates), the primitives, lines and points, the Transform hierarchy, DEF names,\n"
            "shared meshes for USE, PROTO instances expanded, materials as metallic-roughness, textures\n"
            "embedded, lights and viewpoints. Whatever cannot be carried (sensors, Script, Text, ...) is a\n"
            "warning naming the node and its position. See docs/gltf.md.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().size() != 1) return args.usageError("expected one IN.wrl");
  ParseOptions po;
  if (!parseOptionsFrom(args, po)) return kExitUsage;
  GltfOptions go;
  if (!gltfOptionsFrom(args, go)) return kExitUsage;
  auto scene = loadScene(args.positionals()[0], po);
  if (!scene) return kExitError;
  DiagnosticSink sink;
  GltfReport report;
  std::string bytes;
  bool ok = sceneToGltf(*scene, go, bytes, &report, sink);
  printDiagnostics(sink, args.has("--quiet"));
  if (!ok || sink.hasErrors()) return kExitError;
  if (!writeOutput(args.get("--output"), bytes, "convert")) return kExitError;
  printGltfReport(report, args.get("--output"), "convert");
  return kExitOk;
}

}  // namespace iface::cli
