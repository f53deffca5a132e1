// iface convert IN.wrl -o OUT.glb|OUT.gltf: a VRML97 scene as glTF 2.0.
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "cli/convert_batch.h"
#include "cli/common.h"
#include "cli/gltf_common.h"
#include "iface/base/file_io.h"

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
          {"--dense-targets", "", false, false, "", "store every morph target densely (no sparse or data-less "
                                                    "accessors), for viewers with sparse-accessor bugs (docs/viewers.md)"},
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
  o.dense_targets = args.has("--dense-targets");
  if (o.draco && o.meshopt) {
    args.usageError("choose --draco or --meshopt, not both");
    return false;
  }
  return true;
}

void printGltfReport(const GltfReport& r, const std::string& out, const std::string& verb) {
  std::fprintf(stderr, "iface %s: %zu nodes, %zu meshes, %zu materials, %zu textures", verb.c_str(), r.nodes, r.meshes,
               r.materials, r.textures);
  if (r.shared_meshes) std::fprintf(stderr, " (%zu shapes share an equal mesh)", r.shared_meshes);
  if (r.merged_primitives) std::fprintf(stderr, " (%zu static primitives joined by material)", r.merged_primitives);
  if (r.morph_targets) {
    std::fprintf(stderr, ", %zu morph targets (%zu sparse", r.morph_targets, r.sparse_targets);
    if (r.color_targets) std::fprintf(stderr, ", %zu with colours", r.color_targets);
    if (r.dropped_deltas) std::fprintf(stderr, "; %zu deltas below the tolerance left out", r.dropped_deltas);
    std::fprintf(stderr, ")");
  }
  if (r.animations) std::fprintf(stderr, ", %zu animation channels", r.channels);
  if (r.material_channels) std::fprintf(stderr, ", %zu of them material colours", r.material_channels);
  if (r.frames) std::fprintf(stderr, " (weights: %zu frames -> %zu keys)", r.frames, r.keys_after);
  std::fprintf(stderr, " -> %s (%zu bytes)\n", out.c_str(), r.bytes);
  if (!r.not_carried.empty()) {
    std::fprintf(stderr, "not carried into glTF:");
    for (const auto& [type, count] : r.not_carried) std::fprintf(stderr, " %s x%zu", type.c_str(), count);
    std::fprintf(stderr, "\n");
  }
}

namespace {


// The summary a batch run reads back from each file's conversion (--result-json).
void writeResult(const std::string& path, bool ok, const DiagnosticSink& parse, const DiagnosticSink& exporter,
                 const Scene* scene, std::size_t bytes) {
  if (path.empty()) return;
  std::size_t warnings = parse.warningCount() + exporter.warningCount();
  std::string first_error;
  for (const DiagnosticSink* s : {&parse, &exporter})
    for (const Diagnostic& d : s->diagnostics())
      if (d.severity == Severity::kError && first_error.empty()) first_error = formatDiagnostic(d);
  std::string j = "{\"status\": " + jsonString(ok ? "ok" : "failed") + ", \"warnings\": " + std::to_string(warnings) +
                  ", \"output_bytes\": " + std::to_string(bytes);
  if (!first_error.empty()) j += ", \"error\": " + jsonString(first_error);
  j += ", \"dropped\": [";
  if (scene) {
    bool first = true;
    for (const DroppedItem& d : scene->dropped) {
      static const char* kKinds[] = {"node", "field", "value", "route", "statement"};
      j += first ? "" : ", ";
      first = false;
      j += "{\"kind\": " + jsonString(kKinds[static_cast<int>(d.kind)]) + ", \"name\": " + jsonString(d.name) +
           ", \"file\": " + jsonString(fileName(d.loc.file)) + ", \"line\": " + std::to_string(d.loc.line) +
           ", \"col\": " + std::to_string(d.loc.col);
      if (!d.extension.empty()) j += ", \"extension\": " + jsonString(d.extension);
      j += "}";
    }
  }
  j += "]}\n";
  // A batch run that finds no result counts the file as failed; say why here.
  if (Result<void> written = writeFile(path, j); !written)
    std::fprintf(stderr, "iface convert: error: %s\n", written.error().c_str());
}

bool parseShard(const std::string& s, std::size_t& i, std::size_t& n) {
  std::size_t slash = s.find('/');
  if (slash == std::string::npos) return false;
  auto a = parseCount(s.substr(0, slash)), b = parseCount(s.substr(slash + 1));
  if (!a || !b || *b == 0 || *a >= *b) return false;
  i = static_cast<std::size_t>(*a);
  n = static_cast<std::size_t>(*b);
  return true;
}

}  // namespace

int runConvert(int argc, char** argv) {
  std::vector<OptionSpec> opts = vrmlInputOptions();
  opts.push_back(strictOption());
  for (const OptionSpec& o : gltfOutputOptions()) opts.push_back(o);
  opts.push_back({"--keep-nodes", "", false, false, "", "with --meshopt: keep every node and mesh as the file has them "
                                                       "(by default the shapes nothing animates are joined by material)"});
  opts.push_back({"--jobs", "-j", true, false, "N", "trees: convert N files at once, each in its own process (default 1)"});
  opts.push_back({"--shard", "", true, false, "I/N", "trees: convert only slice I of N (0 <= I < N), by a hash of each "
                                                     "file's path; see docs/batch.md"});
  opts.push_back({"--report", "", true, false, "FILE", "trees: the JSON-lines report (default OUTDIR/report.jsonl)"});
  opts.push_back({"--force", "", false, false, "", "trees: convert files whose output is already newer than the input"});
  opts.push_back({"--result-json", "", true, false, "FILE", "one file: also write a JSON summary of the conversion "
                                                            "(status, warnings, dropped nodes) to FILE"});
  Args args("convert", "IN.wrl -o OUT.glb|OUT.gltf [--draco | --meshopt]\n       iface convert DIR... -o OUTDIR [-j N] [--shard I/N]",
            "Converts a VRML97 scene to glTF 2.0: IndexedFaceSet in full (any polygons, creases, colours,\n"
            "texture coordinates), the primitives, lines and points, the Transform hierarchy, DEF names,\n"
            "shared meshes for USE, PROTO instances expanded, materials as metallic-roughness, textures\n"
            "embedded, lights and viewpoints. Whatever cannot be carried (sensors, Script, Text, ...) is a\n"
            "warning naming the node and its position. See docs/gltf.md.\n"
            "Legacy content is read leniently: nodes of unknown type (other browsers' extensions) are\n"
            "skipped with their body, unknown fields with their value, each with a warning, and the report\n"
            "counts them; VRML 1.0 files are read too. --strict refuses such files instead.\n"
            "Given directories (or several files), every .wrl, .wrl.gz and .wrz below them is converted\n"
            "into the same place under OUTDIR, one process per file, with a JSON-lines report of every\n"
            "file; outputs newer than their input are kept (a second run converts nothing, a stopped run\n"
            "resumes). A bad file never stops the run; the exit status is 1 when any file failed.\n"
            "See docs/batch.md.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().empty()) return args.usageError("expected IN.wrl (or directories)");
  bool batch = args.positionals().size() > 1;
  for (const std::string& p : args.positionals()) batch = batch || std::filesystem::is_directory(p);
  if (batch) {
    BatchOptions bo;
    bo.inputs = args.positionals();
    bo.out_dir = args.get("--output");
    if (bo.out_dir.empty()) return args.usageError("-o OUTDIR is required");
    if (endsWith(bo.out_dir, ".glb") || endsWith(bo.out_dir, ".gltf"))
      return args.usageError("with directories or several inputs, -o names an output directory");
    if (args.has("--jobs")) {
      auto j = parseCount(args.get("--jobs"));
      if (!j || *j < 1 || *j > 256) return args.usageError("--jobs needs a number from 1 to 256");
      bo.jobs = static_cast<int>(*j);
    }
    if (args.has("--shard") && !parseShard(args.get("--shard"), bo.shard, bo.shards))
      return args.usageError("--shard needs I/N with 0 <= I < N");
    bo.report = args.get("--report");
    bo.force = args.has("--force");
    for (const char* flag : {"--draco", "--meshopt", "--keep-nodes", "--dense-targets", "--strict", "--inline", "--no-externproto"})
      if (args.has(flag)) bo.pass_args.push_back(flag);
    for (const char* opt : {"--root", "--max-size", "--max-expanded"})
      if (args.has(opt)) bo.pass_args.insert(bo.pass_args.end(), {opt, args.get(opt)});
    return runConvertBatch(bo);
  }
  for (const char* o : {"--jobs", "--shard", "--report", "--force"})
    if (args.has(o)) return args.usageError(std::string(o) + " is for directories (iface convert DIR... -o OUTDIR)");
  ParseOptions po;
  if (!parseOptionsFrom(args, po)) return kExitUsage;
  lenientFrom(args, true, po);
  GltfOptions go;
  if (!gltfOptionsFrom(args, go)) return kExitUsage;
  go.keep_nodes = args.has("--keep-nodes");
  if (go.keep_nodes && !go.meshopt) return args.usageError("--keep-nodes is for --meshopt (without it no node is joined)");
  const std::string result = args.get("--result-json");
  DiagnosticSink psink;
  auto scene = parseVrmlFile(args.positionals()[0], po, psink);
  printDiagnostics(psink, args.has("--quiet"));
  go.resolver = po.resolver;  // textures under the same --root and --max-size as the scene
  DiagnosticSink sink;
  if (psink.hasErrors()) {
    writeResult(result, false, psink, sink, scene.get(), 0);
    return kExitError;
  }
  GltfReport report;
  GltfBytes bytes;
  bool ok = sceneToGltf(*scene, go, bytes, &report, sink);
  printDiagnostics(sink, args.has("--quiet"));
  if (!ok || sink.hasErrors() || !writeOutput(args.get("--output"), bytes.pieces(), "convert")) {
    writeResult(result, false, psink, sink, scene.get(), 0);
    return kExitError;
  }
  printGltfReport(report, args.get("--output"), "convert");
  if (std::string d = droppedSummary(scene->dropped); !d.empty()) std::fprintf(stderr, "iface convert: %s\n", d.c_str());
  writeResult(result, true, psink, sink, scene.get(), bytes.size());
  // The process ends here: its memory goes back to the system at once, and freeing a large
  // scene node by node first was 3 % of a conversion. (Batch conversion runs each file in a
  // child process of its own.) Sanitizer builds free it, so that leak checks stay meaningful.
#if !defined(__SANITIZE_ADDRESS__)
  (void)scene.release();
#endif
  return kExitOk;
}

}  // namespace iface::cli
