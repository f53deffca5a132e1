// Normals of posed faces (clause 6.23 creaseAngle, normalPerVertex): the one normals computation
// (MeshTopology, geom/topology.h), on a topology built once per coordIndex and reused for every pose.
#pragma once

#include <memory>
#include <vector>

#include "iface/base/math.h"
#include "iface/geom/mesh.h"
#include "iface/geom/topology.h"
#include "iface/scene/node.h"

namespace iface {

// The topology of an IndexedFaceSet's faces for `point_count` points, shared by every call with the
// same coordIndex content (a small per-thread cache): the adjacency is built once per mesh, not
// once per pose.
std::shared_ptr<const MeshTopology> faceSetTopology(const Node& ifs, std::size_t point_count);

// Per-corner normals of an IndexedFaceSet with the given points (crease normals, or one per face
// for normalPerVertex FALSE), in splitFaces(coordIndex) corner order; empty when an index is out
// of range. For the canonical points these are exactly the normals buildIndexedFaceSet makes.
std::vector<Vec3> cornerNormals(const Node& ifs, const std::vector<Vec3>& points);

// Per-vertex normals of `base` (a TriMesh built from `ifs` with its canonical points) for posed
// points: the corners that made each vertex average their posed normals (while they agree, the
// vertex takes their normal exactly, so at the canonical points the result is base.normals bit for
// bit when the normals were computed). The vertex split of the canonical mesh is kept, so the
// result lines up with base.normals (morph target deltas are result - base.normals).
std::vector<Vec3> posedVertexNormals(const Node& ifs, const TriMesh& base, const std::vector<Vec3>& points);

// New vectors for an IndexedFaceSet's explicit Normal node, recomputed from posed points and
// keeping its indexing (normalIndex / normalPerVertex): corners sharing a normal average their
// crease normals. Empty when the face set has no Normal node.
std::vector<Vec3> recomputeExplicitNormals(const Node& ifs, const std::vector<Vec3>& points);

}  // namespace iface
