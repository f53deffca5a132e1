// Normals of posed faces (clause 6.23 creaseAngle, normalPerVertex), computed with OpenMesh.
#pragma once

#include <vector>

#include "iface/base/math.h"
#include "iface/geom/mesh.h"
#include "iface/scene/node.h"

namespace iface {

// Per-corner crease normals of an IndexedFaceSet with the given points (OpenMesh when the faces
// are manifold, the plain implementation otherwise), in splitFaces(coordIndex) corner order.
std::vector<Vec3> cornerNormals(const Node& ifs, const std::vector<Vec3>& points);

// Per-vertex normals of `base` (a TriMesh built from `ifs` with its canonical points) for posed
// points: the corners that made each vertex average their posed normals. The vertex split of
// the canonical mesh is kept, so the result lines up with base.normals (morph target deltas are
// result - base.normals).
std::vector<Vec3> posedVertexNormals(const Node& ifs, const TriMesh& base, const std::vector<Vec3>& points);

// New vectors for an IndexedFaceSet's explicit Normal node, recomputed from posed points and
// keeping its indexing (normalIndex / normalPerVertex): corners sharing a normal average their
// crease normals. Empty when the face set has no Normal node.
std::vector<Vec3> recomputeExplicitNormals(const Node& ifs, const std::vector<Vec3>& points);

}  // namespace iface
