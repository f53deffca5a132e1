// Sound with a baked VRML97 animation (clauses 6.42 Sound, 6.2 AudioClip, 6.50 TimeSensor): the
// scene's soundtrack starts with the animation's TimeSensor, so any VRML97 browser plays both in
// sync. docs/lipsync.md, docs/vrml-bake.md.
#pragma once

#include <string>

#include "iface/base/diagnostics.h"
#include "iface/scene/node.h"

namespace iface {

// Adds `Sound { source DEF IFACE_Sound AudioClip { url "URL" } spatialize FALSE ... }` and
// `ROUTE <clock>.cycleTime TO IFACE_Sound.set_startTime`, where <clock> is the scene's first
// TimeSensor at the root (the baker's). The TimeSensor sends cycleTime when it becomes active and
// at every loop (clause 6.50), so the soundtrack, as long as the cycle, restarts with every cycle.
// False (with an error) when the scene has no TimeSensor.
bool addVrmlSoundtrack(Scene& scene, const std::string& url, const std::string& description, DiagnosticSink& sink);

}  // namespace iface
