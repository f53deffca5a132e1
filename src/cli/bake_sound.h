// The soundtrack of `iface bake`: the sounds a scene script starts (`start ACTION in GROUP sound
// FILE`), mixed into one WAV file beside the output and referenced by it (docs/lipsync.md).
#pragma once

#include <string>
#include <vector>

#include "cli/anim_common.h"
#include "iface/anim/timeline.h"

namespace iface::cli {

struct BakeSound {
  std::string path;       // the WAV file to write beside the output ("" when the script has no sound)
  std::string uri;        // its name relative to the output
  double duration = 0;    // the animation's cycle. Unit: seconds.
  std::vector<float> samples;
  int rate = 0;           // Unit: hertz.
};

// Mixes the script's sounds over the timeline's length. False after printing an error (a sound
// that cannot be read); nothing is written yet.
bool prepareBakeSound(const AnimationInputs& in, const anim::WeightTimeline& tl, const std::string& out, BakeSound& sound,
                      bool quiet);
// Writes the WAV file (when there is one). False after printing an error.
bool writeBakeSound(const BakeSound& sound);

}  // namespace iface::cli
