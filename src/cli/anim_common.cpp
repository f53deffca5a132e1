#include "cli/anim_common.h"

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "cli/common.h"
#include "iface/anim/timeline.h"
#include "iface/base/text.h"

namespace iface::cli {

std::vector<OptionSpec> animationOptions(bool with_script) {
  std::vector<OptionSpec> o = {
      {"--actions", "-a", true, true, "FILE", "action file (the paper's action language); repeat"},
      {"--expressions", "-x", true, true, "FILE", "expression set (named weight arrays over the rig's expressions); repeat"},
      {"--fps", "", true, false, "N", "frames per second (default 30)"},
      {"--seed", "", true, false, "N", "seed of the random curves (default: the script's, else 0)"},
      {"--root", "", true, false, "DIR", "confine every include to this directory tree (for untrusted input)"},
  };
  if (with_script) {
    o.push_back({"--script", "", true, false, "FILE", "scene script (groups and timed commands)"});
    o.push_back({"--duration", "", true, false, "S", "seconds to play (default: until the script's last action ends)"});
  }
  return o;
}

bool loadAnimationInputs(const Args& args, bool need_script, AnimationInputs& out, bool* usage) {
  *usage = false;
  if (args.positionals().size() != 1) {
    *usage = true;
    args.usageError("expected one RIG");
    return false;
  }
  if (args.all("--actions").empty()) {
    *usage = true;
    args.usageError("at least one --actions FILE is required");
    return false;
  }
  if (need_script && !args.has("--script")) {
    *usage = true;
    args.usageError("--script FILE is required");
    return false;
  }
  if (args.has("--fps")) {
    auto f = parseNumber(args.get("--fps"));
    if (!f || !(*f > 0) || !std::isfinite(*f) || *f > 10000) {
      *usage = true;
      args.usageError("--fps needs a number of frames per second above 0 (at most 10000)");
      return false;
    }
    out.fps = *f;
  }
  if (args.has("--duration")) {
    auto d = parseNumber(args.get("--duration"));
    if (!d || *d < 0 || !std::isfinite(*d) || *d > 86400) {
      *usage = true;
      args.usageError("--duration needs seconds >= 0 (at most a day)");
      return false;
    }
    out.duration = *d;
  }
  if (args.has("--seed")) {
    auto s = parseCount(args.get("--seed"));
    if (!s) {
      *usage = true;
      args.usageError("--seed needs a whole number >= 0");
      return false;
    }
    out.seed = static_cast<std::uint64_t>(*s);
  }
  DiagnosticSink sink;
  out.rig = FaceRig::load(args.positionals()[0], sink);
  if (!out.rig) {
    printDiagnostics(sink);
    return false;
  }
  anim::AnimationFiles files;
  files.expression_files = args.all("--expressions");
  files.action_files = args.all("--actions");
  files.script_file = args.get("--script");
  ResolverOptions ro;
  ro.root = args.get("--root");
  out.resolver = std::make_shared<FileResolver>(std::move(ro));
  out.animation = anim::loadAnimation(out.rig->expressionNames(), files, sink, out.resolver);
  printDiagnostics(sink);
  if (!out.animation) return false;
  if (out.animation->script) {
    double duration = out.duration ? *out.duration : anim::naturalDuration(*out.animation->script, *out.animation->library);
    std::size_t frames = anim::frameCount(out.fps, duration);
    if (frames > anim::kMaxTimelineFrames) {
      std::fprintf(stderr,
                   "%s: error: the scene would be %s frames at %s fps, more than %zu (the timeline frame limit); "
                   "lower --fps or --duration\n",
                   files.script_file.c_str(), frames == SIZE_MAX ? "too many" : std::to_string(frames).c_str(),
                   formatDouble(out.fps).c_str(), anim::kMaxTimelineFrames);
      return false;
    }
  }
  return true;
}

anim::WeightTimeline timelineFor(const AnimationInputs& in) {
  const anim::Script& script = *in.animation->script;
  double duration = in.duration ? *in.duration : anim::naturalDuration(script, *in.animation->library);
  return anim::renderTimeline(in.animation->library, script, in.fps, duration, in.seed);
}

}  // namespace iface::cli
