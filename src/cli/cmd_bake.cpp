// iface bake: the composited animation of a rig baked into a file — glTF morph-target animation
// (.glb/.gltf).
#include <cstdio>

#include "cli/anim_common.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/gltf_common.h"

namespace iface::cli {

int runBake(int argc, char** argv) {
  std::vector<OptionSpec> opts = animationOptions(true);
  for (const OptionSpec& o : gltfOutputOptions()) opts.push_back(o);
  opts.push_back({"--tolerance", "", true, false, "W", "keyframe reduction tolerance in weight (default 0.001)"});
  Args args("bake",
            "RIG --actions FILE... [--expressions FILE...] --script FILE [--fps N] [--duration S] [--seed N] -o OUT.glb|OUT.gltf",
            "Plays the scene script (as `iface weights` does, with the same inputs and options) and bakes it:\n"
            "every expression of the rig becomes a morph target (sparse where smaller), the weight\n"
            "timeline a LINEAR `weights` channel with keyframes reduced within the tolerance, and rigid\n"
            "changes node rotation/translation/scale channels. See docs/gltf.md.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  GltfOptions go;
  if (!gltfOptionsFrom(args, go)) return kExitUsage;
  if (args.has("--tolerance")) {
    auto t = parseNumber(args.get("--tolerance"));
    if (!t || *t < 0) return args.usageError("--tolerance needs a weight >= 0");
    go.weight_tolerance = *t;
  }
  AnimationInputs in;
  bool usage = false;
  if (!loadAnimationInputs(args, true, in, &usage)) return usage ? kExitUsage : kExitError;
  anim::WeightTimeline tl = timelineFor(in);
  DiagnosticSink sink;
  GltfReport report;
  std::string bytes;
  bool ok = rigToGltf(*in.rig, &tl, go, bytes, &report, sink);
  printDiagnostics(sink, args.has("--quiet"));
  if (!ok || sink.hasErrors()) return kExitError;
  if (!writeOutput(args.get("--output"), bytes, "bake")) return kExitError;
  printGltfReport(report, args.get("--output"), "bake");
  return kExitOk;
}

}  // namespace iface::cli
