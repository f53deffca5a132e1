// iface refine: a rig's face subdivided (Loop or Catmull-Clark, OpenMesh's subdividers), every
// expression carried through the same subdivision (docs/rig.md).
#include <cstdio>
#include <string>

#include "cli/commands.h"
#include "cli/common.h"
#include "iface/rig/refine.h"

namespace iface::cli {

int runRefine(int argc, char** argv) {
  Args args("refine", "RIG --subdivide N -o RIG2 [--scheme loop|catmull-clark]",
            "Refines a face rig: every IndexedFaceSet of the canonical face is subdivided N times, and so\n"
            "is each expression's face (the canonical face plus that expression at weight 1), and the rig\n"
            "is extracted again from the refined faces with the rig's own tolerance. An expression's new\n"
            "offsets are its subdivided face minus the subdivided canonical face; rigid changes and\n"
            "other fields carry through unchanged. Loop (the default) works on triangles (polygons are\n"
            "triangulated first) and multiplies the faces by 4 per step; Catmull-Clark turns an n-gon\n"
            "into n quads per step. Colours and texture coordinates are interpolated linearly within\n"
            "each original face; explicit normals are dropped (viewers recompute them). Meshes that\n"
            "cannot be subdivided (non-manifold, inconsistent winding) are kept, with a warning.",
            {{"--subdivide", "-n", true, false, "N", "subdivision steps, 1 to 4"},
             {"--scheme", "", true, false, "S", "loop (default) or catmull-clark"},
             {"--output", "-o", true, false, "RIG2", "the refined rig file to write"}});
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().size() != 1) return args.usageError("expected one RIG");
  if (!args.has("--output")) return args.usageError("-o RIG2 is required");
  if (!args.has("--subdivide")) return args.usageError("--subdivide N is required");
  RefineOptions ro;
  // Each step multiplies the faces by about 4: 4 steps turn a 300-vertex face into ~75,000
  // vertices; more is almost certainly a mistake. Unit: steps.
  constexpr long long kMaxSteps = 4;
  auto n = parseCount(args.get("--subdivide"));
  if (!n || *n < 1 || *n > kMaxSteps) return args.usageError("--subdivide needs a whole number from 1 to 4");
  ro.levels = static_cast<int>(*n);
  const std::string scheme = args.get("--scheme", "loop");
  if (scheme == "loop") ro.scheme = SubdivisionScheme::kLoop;
  else if (scheme == "catmull-clark") ro.scheme = SubdivisionScheme::kCatmullClark;
  else return args.usageError("--scheme must be loop or catmull-clark, not '" + scheme + "'");
  DiagnosticSink sink;
  auto rig = FaceRig::load(args.positionals()[0], sink);
  if (!rig) {
    printDiagnostics(sink);
    return kExitError;
  }
  RefineReport report;
  auto refined = refineRig(*rig, ro, sink, &report);
  printDiagnostics(sink);
  if (!refined) return kExitError;
  if (Result<void> saved = refined->save(args.get("--output")); !saved) {
    std::fprintf(stderr, "iface refine: error: %s\n", saved.error().c_str());
    return kExitError;
  }
  std::fprintf(stderr, "iface refine: %zu meshes refined (%zu kept), %zu -> %zu points, %zu -> %zu faces -> %s\n",
               report.meshes_refined, report.meshes_kept, report.points_before, report.points_after,
               report.faces_before, report.faces_after, args.get("--output").c_str());
  return kExitOk;
}

}  // namespace iface::cli
