// Baking an animated face into plain VRML97 (clauses 6.50 TimeSensor, 6.14 CoordinateInterpolator,
// 6.31 NormalInterpolator, 6.32 OrientationInterpolator, 6.37 PositionInterpolator, 4.10 ROUTE):
// a file any VRML97 browser plays without this project's code. docs/vrml-bake.md.
#pragma once

#include <memory>

#include "iface/anim/timeline.h"
#include "iface/base/diagnostics.h"
#include "iface/rig/rig.h"
#include "iface/scene/node.h"

namespace iface {

struct VrmlBakeOptions {
  // The TimeSensor loops (plays from load, again and again). Without it the animation plays once
  // each time the face is clicked (a TouchSensor starts the TimeSensor): a TimeSensor that is not
  // looping cannot start at load time in plain VRML97.
  bool loop = false;
  // Keyframe reduction for point, position and scale tracks: a key is dropped when every value
  // stays within this of the sampled one. Unit: scene units; 0 means 1e-4 of the face's
  // bounding-box diagonal.
  double tolerance = 0;
  // Rotation tracks. Unit: radians.
  double rotation_tolerance = 0.0005;
  // The compact form: the rig's sparse offsets in a PROTO whose Script blends them from per-
  // expression ScalarInterpolator weights (needs an ECMAScript browser; much smaller files).
  bool compact = false;
  // For the compact form: weights keyframe tolerance. Unit: weight.
  double weight_tolerance = 0.001;
};

struct VrmlBakeReport {
  std::size_t frames = 0;
  std::size_t interpolators = 0;
  std::size_t keys = 0;  // keys written over all interpolators
  double tolerance = 0;  // the point tolerance used (scene units)
};

// The canonical face plus the TimeSensor, interpolators and ROUTEs that play the timeline.
// Returns nullptr after an error.
std::unique_ptr<Scene> bakeToVrml(const FaceRig& rig, const anim::WeightTimeline& timeline, const VrmlBakeOptions& opts,
                                  VrmlBakeReport* report, DiagnosticSink& sink);

}  // namespace iface
