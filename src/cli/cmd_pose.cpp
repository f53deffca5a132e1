// iface pose RIG (--weights "..." | --set NAME=W ...) -o OUT.wrl: the face in one pose.
#include <cstdio>
#include <sstream>

#include "cli/commands.h"
#include "cli/common.h"
#include "exporters/vrml/writer.h"
#include "iface/rig/rig.h"

namespace iface::cli {

bool weightsFromArgs(const Args& args, const FaceRig& rig, std::vector<float>& w) {
  if (args.has("--weights") && args.has("--set")) {
    args.usageError("give --weights or --set, not both");
    return false;
  }
  w.assign(rig.expressionNames().size(), 0.0f);
  if (args.has("--weights")) {
    std::istringstream in(args.get("--weights"));
    std::string tok;
    std::size_t i = 0;
    while (in >> tok) {
      auto v = parseNumber(tok);
      if (!v) {
        args.usageError("--weights: '" + tok + "' is not a number");
        return false;
      }
      if (i >= w.size()) {
        args.usageError("--weights has more than the rig's " + std::to_string(w.size()) + " expressions");
        return false;
      }
      w[i++] = static_cast<float>(*v);
    }
    return true;
  }
  if (Result<void> set = weightsFromSettings(rig, args.all("--set"), w); !set) {
    args.usageError("--set: " + set.error());
    return false;
  }
  return true;
}

int runPose(int argc, char** argv) {
  Args args("pose", "RIG (--weights \"w1 w2 ...\" | --set NAME=W ...) -o OUT.wrl",
            "Writes a VRML97 face in one pose: the rig's canonical face with each expression added\n"
            "times its weight (paper section 3). Weights are unbounded; a negative weight gives the\n"
            "opposite expression. --weights lists weights in the rig's expression order (missing ones\n"
            "are 0); --set names them. All zeros give the canonical face.",
            {{"--weights", "-w", true, false, "\"W1 W2 ...\"", "weights in the rig's expression order"},
             {"--set", "-s", true, true, "NAME=W", "one expression's weight (repeat)"},
             {"--output", "-o", true, false, "OUT.wrl", "where to write (default stdout)"}});
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().size() != 1) return args.usageError("expected one RIG");
  DiagnosticSink sink;
  auto rig = FaceRig::load(args.positionals()[0], sink);
  printDiagnostics(sink);
  if (!rig) return kExitError;
  std::vector<float> w;
  if (!weightsFromArgs(args, *rig, w)) return kExitUsage;
  auto scene = rig->poseScene(w);
  return writeOutput(args.get("--output"), writeVrml(*scene), "pose") ? kExitOk : kExitError;
}

}  // namespace iface::cli
