// Baking an animated face into plain VRML97 (clauses 6.50 TimeSensor, 6.14 CoordinateInterpolator,
// 6.31 NormalInterpolator, 6.32 OrientationInterpolator, 6.37 PositionInterpolator, 4.10 ROUTE):
// a file any VRML97 browser plays without this project's code. docs/vrml-bake.md.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "iface/anim/timeline.h"
#include "iface/bake/baked.h"
#include "iface/base/diagnostics.h"
#include "iface/rig/rig.h"
#include "iface/scene/node.h"

namespace iface {

struct VrmlBakeOptions {
  // The TimeSensor loops (plays from load, again and again). Without it the animation plays once
  // each time the face is clicked (a TouchSensor starts the TimeSensor): a TimeSensor that is not
  // looping cannot start at load time in plain VRML97.
  bool loop = false;
  // The compact form: the rig's sparse offsets in a PROTO whose Script blends them from per-
  // expression ScalarInterpolator weights (needs an ECMAScript browser; much smaller files).
  bool compact = false;
  // The plain form's moving meshes (docs/vrml-bake.md, "Moving parts"): split into parts when
  // that writes fewer characters than one interpolator for the whole mesh (kSmaller: the smallest
  // of the whole mesh, its parts by keys with their own normals, and the shared form), always
  // into parts by keys where the face set allows it (kSplit), always into the shared form where
  // it allows it (kShared: a still part with its own normals and one moving part with the
  // browser's), or never (kWhole: the scene's shapes as they are, the browser making the
  // normals).
  enum class MeshParts { kSmaller, kSplit, kShared, kWhole };
  MeshParts parts = MeshParts::kSmaller;
  // The plain form's moving meshes keyed along their paths (docs/vrml-bake.md, "Paced keys"): a
  // ScalarInterpolator per mesh takes the clock's fraction to the place along the path that its
  // Coordinate- and NormalInterpolators are keyed at, so that keys are needed where the path
  // turns, not where its speed changes. False: keyed by the clock (iface bake --no-pace).
  bool pace = true;
  // The plain form's split or whole-interpolated moving meshes written on the grid of their
  // rounding (docs/vrml-bake.md, "Moving parts", 4): integers of grid steps from a centre, under
  // a Transform that scales them back, so each number is its digits alone. False: decimal scene
  // units (iface bake --no-grid).
  bool grid = true;
  // For bakeToVrml from a timeline: the tolerances of the bake stage (points and translations
  // within tolerance.position of the face's size, rotations, scales, colours; the compact form's
  // weight curves within tolerance.weight).
  BakeTolerance tolerance;
};

// The MeshParts an option names ("smaller", "split", "shared", "whole"; iface bake --parts, the Python
// module's parts=); false for any other name.
bool meshPartsNamed(std::string_view name, VrmlBakeOptions::MeshParts& out);

// What the VRML bake needs from the bake stage: the plain form needs the moved points.
BakeContent vrmlBakeContent(const VrmlBakeOptions& opts);

struct VrmlBakeReport {
  std::size_t frames = 0;
  std::size_t interpolators = 0;
  std::size_t keys = 0;  // keys written over all interpolators
  double tolerance = 0;  // the point tolerance used. Unit: scene units.
  // The parts moving meshes were split into (docs/vrml-bake.md, "Moving parts").
  struct Part {
    std::string mesh;             // the rig mesh's key
    std::size_t points = 0;       // its points (the seam points counted in every part holding them)
    std::size_t keys = 0;         // of its CoordinateInterpolator; 0: the part never moves
    std::size_t normal_keys = 0;  // of its NormalInterpolator; 0: its normals never change
    bool whole = false;           // the mesh kept whole (one part; the browser's normals unless the
                                  // face set has its own, which then follow at normal_keys)
    bool browser_normals = false;  // a moving part without normals of its own: the browser's
  };
  std::vector<Part> parts;
};

// The canonical face plus the TimeSensor, interpolators and ROUTEs that play the baked animation
// (made from this rig with at least vrmlBakeContent(opts)). Returns nullptr after an error.
std::unique_ptr<Scene> bakeToVrml(const FaceRig& rig, const BakedAnimation& baked, const VrmlBakeOptions& opts,
                                  VrmlBakeReport* report, DiagnosticSink& sink);

// The same from a timeline: the bake stage with opts.tolerance, then the above.
std::unique_ptr<Scene> bakeToVrml(const FaceRig& rig, const anim::WeightTimeline& timeline, const VrmlBakeOptions& opts,
                                  VrmlBakeReport* report, DiagnosticSink& sink);

}  // namespace iface
