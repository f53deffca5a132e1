// Refining a rig (`iface refine`): every IndexedFaceSet of the face subdivided (Loop or
// Catmull-Clark, OpenMesh's subdividers), the canonical face and every expression through the same
// subdivision, so a low-poly legacy head becomes a smooth one that keeps its expressions.
#pragma once

#include <memory>

#include "iface/base/diagnostics.h"
#include "iface/geom/subdivide.h"
#include "iface/rig/rig.h"

namespace iface {

struct RefineOptions {
  SubdivisionScheme scheme = SubdivisionScheme::kLoop;
  int levels = 1;  // subdivision steps; each multiplies the face count by 4 (Loop) or about 4
};

struct RefineReport {
  std::size_t meshes_refined = 0, meshes_kept = 0;
  std::size_t points_before = 0, points_after = 0;  // over the refined meshes
  std::size_t faces_before = 0, faces_after = 0;
};

// The rig with each IndexedFaceSet refined: the canonical face and each expression at weight 1
// are subdivided alike and the rig is extracted again from them (with the rig's tolerance), so an
// expression's new offsets are its subdivided face minus the subdivided canonical face; rigid
// changes and other fields carry through unchanged. Colours and texture coordinates are
// interpolated linearly within each original face; explicit normals are dropped (with a warning:
// the viewer recomputes them under the same creaseAngle). A mesh that cannot be subdivided
// (non-manifold, inconsistent winding) is kept as it is, with a warning naming it and the face.
// Returns nullptr on errors.
std::unique_ptr<FaceRig> refineRig(const FaceRig& rig, const RefineOptions& opts, DiagnosticSink& sink,
                                   RefineReport* report = nullptr);

}  // namespace iface
