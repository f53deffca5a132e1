#include "cli/bake_sound.h"

#include <cstdio>

#include "cli/common.h"
#include "iface/speech/speech.h"

namespace iface::cli {

bool prepareBakeSound(const AnimationInputs& in, const anim::WeightTimeline& tl, const std::string& out, BakeSound& sound,
                      bool quiet) {
  std::vector<anim::SoundCue> cues = anim::soundCues(*in.animation->script, *in.animation->library);
  if (cues.empty()) return true;
  // The bakers' cycle: from the first frame to the last (exporters/vrml/bake.cpp, rig_export.cpp).
  sound.duration = tl.frames > 1 ? static_cast<double>(tl.frames - 1) / tl.fps : 1.0 / tl.fps;
  std::vector<speech::SoundPlacement> places;
  for (const anim::SoundCue& c : cues) places.push_back({c.time, c.path, c.loc});
  DiagnosticSink sink;
  Result<speech::RawAudio> mix = speech::mixSoundtrack(places, sound.duration, sink);
  printDiagnostics(sink, quiet);
  if (!mix) {
    std::fprintf(stderr, "%s\n", mix.error().c_str());
    return false;
  }
  std::size_t dot = out.find_last_of('.');
  std::size_t slash = out.find_last_of('/');
  std::string stem = (dot != std::string::npos && (slash == std::string::npos || dot > slash)) ? out.substr(0, dot) : out;
  sound.path = stem + ".wav";
  sound.uri = slash == std::string::npos ? sound.path : sound.path.substr(slash + 1);
  sound.samples = std::move(mix->samples);
  sound.rate = mix->rate;
  return true;
}

bool writeBakeSound(const BakeSound& sound) {
  if (sound.path.empty()) return true;
  if (Result<void> written = speech::writeWav(sound.path, sound.samples, sound.rate); !written) {
    std::fprintf(stderr, "iface bake: %s\n", written.error().c_str());
    return false;
  }
  return true;
}

}  // namespace iface::cli
