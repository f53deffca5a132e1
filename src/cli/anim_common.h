// Shared by the verbs that play animations (weights, live, bake): the options and the loading.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cli/args.h"
#include "iface/anim/timeline.h"
#include "iface/rig/rig.h"
#include "parsers/anim/load.h"

namespace iface::cli {

// --actions FILE... --expressions FILE... --script FILE --fps N --duration S --seed N --root DIR
std::vector<OptionSpec> animationOptions(bool with_script);

struct AnimationInputs {
  std::unique_ptr<FaceRig> rig;
  std::optional<anim::Animation> animation;
  double fps = 30;
  std::optional<double> duration;
  std::optional<std::uint64_t> seed;
  // Reads the animation files and the script's includes (--root confines the includes).
  std::shared_ptr<Resolver> resolver;
};

// Loads the rig (positional 0) and the animation files; prints diagnostics. False on any error
// (after a usage message or the diagnostics); *usage says which kind.
bool loadAnimationInputs(const Args& args, bool need_script, AnimationInputs& out, bool* usage);

// The weight timeline the inputs describe (the script played at fps for the duration).
anim::WeightTimeline timelineFor(const AnimationInputs& in);

}  // namespace iface::cli
