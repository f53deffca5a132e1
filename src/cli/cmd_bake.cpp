// iface bake: the composited animation of a rig baked into a file — glTF morph-target animation
// (.glb/.gltf) or plain VRML97 interpolators (.wrl).
#include <cstdio>

#include "cli/anim_common.h"
#include "cli/bake_sound.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "exporters/vrml/bake.h"
#include "exporters/vrml/sound.h"
#include "exporters/vrml/writer.h"
#include "iface/base/file_io.h"
#if IFACE_HAVE_GLTF
#include "cli/gltf_common.h"
#include "exporters/gltf/sound.h"
#endif

namespace iface::cli {

namespace {
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

int runBake(int argc, char** argv) {
  std::vector<OptionSpec> opts = animationOptions(true);
#if IFACE_HAVE_GLTF
  for (OptionSpec o : gltfOutputOptions()) {
    if (o.name == "--output") o.help = "the .glb (binary), .gltf (JSON with embedded data), .wrl (VRML97) or .wrl.gz to write";
    opts.push_back(o);
  }
#else
  opts.push_back({"--output", "-o", true, false, "OUT", "the .wrl to write"});
  opts.push_back({"--quiet", "-q", false, false, "", "do not print warnings"});
#endif
  opts.push_back({"--tolerance", "", true, false, "F",
                  "how far points and translations may stray from the sampled animation, as a fraction of the "
                  "face's size (default 1e-4)"});
  opts.push_back({"--weight-tolerance", "", true, false, "W", "the same for weight curves, in weight units (default 0.001)"});
  opts.push_back({"--rotation-tolerance", "", true, false, "RAD", "the same for rotations, in radians (default 0.0005)"});
  opts.push_back({"--loop", "", false, false, "", ".wrl: loop the animation from load (else a click on the face plays it)"});
  opts.push_back({"--compact", "", false, false, "", ".wrl: a Script blends the sparse offsets from per-expression weights "
                                                     "(smaller; needs ECMAScript)"});
  opts.push_back({"--parts", "", true, false, "HOW",
                  ".wrl: moving meshes split into parts that move and parts that do not where that is smaller "
                  "(smaller, the default), wherever the face set allows it, in parts by keys with their own normals "
                  "(split) or as one still and one moving part with the browser's normals (shared), or never (whole)"});
  opts.push_back({"--no-pace", "", false, false, "",
                  ".wrl: key the moving meshes by the clock, without the ScalarInterpolator per mesh that plays "
                  "them along their paths (larger; docs/vrml-bake.md, Paced keys)"});
  opts.push_back({"--no-grid", "", false, false, "",
                  ".wrl: write the moving meshes' points as decimals in scene units, not as whole numbers of their "
                  "rounding step under a scaling Transform (larger; docs/vrml-bake.md, Moving parts)"});
  Args args("bake",
            "RIG --actions FILE... [--expressions FILE...] --script FILE [--fps N] [--duration S] [--seed N] "
            "-o OUT.glb|OUT.gltf|OUT.wrl|OUT.wrl.gz",
            "Plays the scene script (as `iface weights` does, with the same inputs and options) and bakes it.\n"
            ".glb/.gltf: every expression of the rig becomes a morph target (sparse where smaller), the\n"
            "weight timeline a LINEAR `weights` channel with keyframes reduced within the tolerance, and\n"
            "rigid changes node rotation/translation/scale channels (docs/gltf.md).\n"
            ".wrl: the canonical face with a TimeSensor, a CoordinateInterpolator per moving mesh, or per\n"
            "moving part of it (with its own normals, or the browser's) where that is smaller (--parts), Orientation/Position\n"
            "interpolators for moving transforms and the ROUTEs between them: a file any VRML97 browser\n"
            "plays (docs/vrml-bake.md);\n"
            ".wrl.gz: the same, gzip-compressed (VRML97 browsers read gzip).\n"
            "Sounds the script starts (`start ACTION in GROUP sound FILE`) are mixed into OUT.wav beside the\n"
            "output: .wrl plays it with an AudioClip started by the same TimeSensor; .glb names it in its\n"
            "animation's extras (docs/lipsync.md, docs/gltf.md).",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  std::string out = args.get("--output");
  const bool gzipped = endsWith(out, ".wrl.gz");
  bool to_vrml = endsWith(out, ".wrl") || gzipped;
  // One meaning for each tolerance, whatever the output (iface/bake/baked.h).
  BakeTolerance tolerance;
  for (auto [name, field] : {std::pair{"--tolerance", &tolerance.position}, std::pair{"--weight-tolerance", &tolerance.weight},
                             std::pair{"--rotation-tolerance", &tolerance.rotation}}) {
    if (!args.has(name)) continue;
    std::optional<double> t = parseNumber(args.get(name));
    if (!t || *t < 0) return args.usageError(std::string(name) + " needs a number >= 0");
    *field = *t;
  }
  if (!to_vrml && (args.has("--loop") || args.has("--compact") || args.has("--parts") || args.has("--no-pace") ||
                   args.has("--no-grid")))
    return args.usageError("--loop, --compact, --parts, --no-pace and --no-grid are for .wrl output");
  if (args.has("--no-pace") && args.has("--compact")) return args.usageError("--no-pace is for the plain form, not --compact");
  if (args.has("--no-grid") && args.has("--compact")) return args.usageError("--no-grid is for the plain form, not --compact");
  VrmlBakeOptions::MeshParts parts = VrmlBakeOptions::MeshParts::kSmaller;
  if (args.has("--parts")) {
    const std::string how = args.get("--parts");
    if (!meshPartsNamed(how, parts)) return args.usageError("--parts takes smaller, split, shared or whole, not '" + how + "'");
    if (args.has("--compact")) return args.usageError("--parts is for the plain form, not --compact");
  }
#if IFACE_HAVE_GLTF
  GltfOptions go;
  if (!to_vrml) {
    if (!gltfOptionsFrom(args, go)) return kExitUsage;
    go.tolerance = tolerance;
  }
#else
  if (!to_vrml) return args.usageError("this build writes .wrl only (built without glTF)");
#endif
  if (to_vrml && (args.has("--draco") || args.has("--meshopt"))) return args.usageError("--draco and --meshopt are for glTF");
  AnimationInputs in;
  bool usage = false;
  if (!loadAnimationInputs(args, true, in, &usage)) return usage ? kExitUsage : kExitError;
  anim::WeightTimeline tl = timelineFor(in);
  BakeSound sound;  // the script's sounds, mixed (start ... sound FILE)
  if (!prepareBakeSound(in, tl, out, sound, args.has("--quiet"))) return kExitError;
  DiagnosticSink sink;
  if (to_vrml) {
    VrmlBakeOptions vo;
    vo.loop = args.has("--loop");
    vo.compact = args.has("--compact");
    vo.parts = parts;
    vo.pace = !args.has("--no-pace");
    vo.grid = !args.has("--no-grid");
    vo.tolerance = tolerance;
    VrmlBakeReport report;
    auto scene = bakeToVrml(*in.rig, tl, vo, &report, sink);
    if (scene && !sound.uri.empty()) addVrmlSoundtrack(*scene, sound.uri, "the scene's sound", sink);
    printDiagnostics(sink, args.has("--quiet"));
    if (!scene || sink.hasErrors() || !writeBakeSound(sound)) return kExitError;
    WriteOptions wo;
    wo.pack_numbers = true;  // the interpolators' key values, several points a line
    std::string text = writeVrml(*scene, wo);
    if (gzipped) text = gzipCompress(text);
    if (!writeOutput(out, text, "bake")) return kExitError;
    std::fprintf(stderr, "iface bake: %zu frames -> %zu interpolators with %zu keys (tolerance %g scene units)%s -> %s (%zu bytes)\n",
                 report.frames, report.interpolators, report.keys, report.tolerance, vo.compact ? ", compact" : "",
                 out.c_str(), text.size());
    // The moving meshes' parts (docs/vrml-bake.md, "Moving parts"), one line per part.
    if (!args.has("--quiet"))
      for (const VrmlBakeReport::Part& p : report.parts) {
        if (p.whole)
          std::fprintf(stderr, "  %s: whole, %zu points, %zu keys, %s\n", p.mesh.c_str(), p.points, p.keys,
                       p.normal_keys ? "its own normals at the same keys" : "the browser's normals");
        else if (p.browser_normals)
          std::fprintf(stderr, "  %s: %zu points, %zu keys, the browser's normals\n", p.mesh.c_str(), p.points, p.keys);
        else std::fprintf(stderr, "  %s: %zu points, %zu keys, %zu normal keys\n", p.mesh.c_str(), p.points, p.keys, p.normal_keys);
      }
    return kExitOk;
  }
#if IFACE_HAVE_GLTF
  GltfReport report;
  std::string bytes;
  bool ok = rigToGltf(*in.rig, &tl, go, bytes, &report, sink);
  if (ok && !sound.uri.empty()) ok = addGltfSoundtrack(bytes, sound.uri, sound.duration, sink);
  printDiagnostics(sink, args.has("--quiet"));
  if (!ok || sink.hasErrors() || !writeBakeSound(sound)) return kExitError;
  if (!writeOutput(out, bytes, "bake")) return kExitError;
  printGltfReport(report, out, "bake");
#endif
  return kExitOk;
}

}  // namespace iface::cli
