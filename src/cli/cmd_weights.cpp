// iface weights: the composited weight timeline of a scene script (paper section 4).
#include <cstdio>

#include "cli/anim_common.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "iface/anim/timeline.h"

namespace iface::cli {

int runWeights(int argc, char** argv) {
  std::vector<OptionSpec> opts = animationOptions(true);
  opts.push_back({"--csv", "", false, false, "", "CSV: a header time,NAME,... (rig order), one row per frame"});
  opts.push_back({"--json", "", false, false, "", "JSON: {fps, names, frames: [{time, weights}]}"});
  opts.push_back({"--output", "-o", true, false, "FILE", "write here instead of stdout"});
  Args args("weights",
            "RIG --actions FILE... [--expressions FILE...] --script FILE --fps N [--duration S] [--seed N] (--csv | --json)",
            "Plays the scene script on the actions and prints the composited weight of every expression\n"
            "of the rig at every frame: what `iface bake` bakes. See docs/animation.md.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.has("--csv") == args.has("--json")) return args.usageError("give exactly one of --csv and --json");
  AnimationInputs in;
  bool usage = false;
  if (!loadAnimationInputs(args, true, in, &usage)) return usage ? kExitUsage : kExitError;
  anim::WeightTimeline tl = timelineFor(in);
  std::string out;
  if (args.has("--csv")) anim::appendTimelineCsv(out, tl);
  else anim::appendTimelineJson(out, tl);
  return writeOutput(args.get("--output"), out, "weights") ? kExitOk : kExitError;
}

}  // namespace iface::cli
