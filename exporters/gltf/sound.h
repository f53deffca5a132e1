// Sound with a baked glTF animation. glTF 2.0 has no audio; the draft KHR_audio_emitter allows
// only MP3 data and cannot tie a source to an animation's start, so the soundtrack is a WAV file
// beside the .glb, named in the animation's `extras` (docs/gltf.md says how a page plays both).
#pragma once

#include <string>

#include "iface/base/diagnostics.h"

namespace iface {

// Adds `"extras": {"sound": {"uri": URI, "mimeType": "audio/wav", "start": 0, "duration": D}}`
// to every animation of a .glb (binary) or .gltf (JSON) file, in place. False (with an error)
// when the bytes are not a glTF file this project wrote.
bool addGltfSoundtrack(std::string& bytes, const std::string& uri, double duration, DiagnosticSink& sink);

}  // namespace iface
