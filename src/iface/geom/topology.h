// The connectivity of one polygon mesh, built once and reused for every pose: crease-angle normals
// (clause 6.23 IndexedFaceSet creaseAngle) computed from the faces around each point, and the
// topology checks of `iface extract` (non-manifold edges, inconsistent winding, holes).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "iface/base/math.h"

namespace iface {

// What is wrong (or noteworthy) with a mesh's connectivity. Faces are numbered in the order they
// were given (splitFaces order for an IndexedFaceSet); points are coordinate indices.
struct TopologyIssues {
  // Edges used by more than two faces (point pairs, smaller index first), and those faces.
  std::vector<std::array<std::uint32_t, 2>> nonmanifold_edges;
  std::vector<std::uint32_t> nonmanifold_faces;
  // Faces whose winding disagrees with their neighbours' (an edge walked the same way by both of
  // its faces). Per connected piece, the smaller of the two orientation classes is reported.
  std::vector<std::uint32_t> flipped_faces;
  // Boundary loops (holes and open borders): the points around each loop, in order, and the faces
  // along it. A border that runs into a non-manifold edge or point may not close (closed false).
  struct Loop {
    std::vector<std::uint32_t> points;
    std::vector<std::uint32_t> faces;
    bool closed = false;
  };
  std::vector<Loop> boundary_loops;
};

// Points read where they are, without a copy: Vec3s, or the x y z floats of an MFVec3f as the
// scene stores them (on a 2-million-point mesh, 25 MB not copied).
class PointSpan {
 public:
  PointSpan(std::span<const Vec3> v) : vec_(v.data()), n_(v.size()) {}  // NOLINT: implicit by design
  PointSpan(const std::vector<Vec3>& v) : vec_(v.data()), n_(v.size()) {}  // NOLINT
  static PointSpan ofFloats(std::span<const float> xyz) {
    PointSpan p;
    p.flt_ = xyz.data();
    p.n_ = xyz.size() / 3;
    return p;
  }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  Vec3 operator[](std::size_t i) const { return vec_ ? vec_[i] : Vec3(flt_[3 * i], flt_[3 * i + 1], flt_[3 * i + 2]); }

 private:
  PointSpan() = default;
  const Vec3* vec_ = nullptr;
  const float* flt_ = nullptr;
  std::size_t n_ = 0;
};

class MeshTopology {
 public:
  MeshTopology();
  ~MeshTopology();
  MeshTopology(MeshTopology&&) noexcept;
  MeshTopology& operator=(MeshTopology&&) noexcept;

  // Polygons stored flat: face f has the points corners[start[f] .. start[f+1]) (start has one
  // entry more than there are faces and begins at 0). Every index must be below point_count and
  // every face must have at least 3 corners (the caller drops the others; valid() says whether
  // the input was usable).
  MeshTopology(std::span<const std::int32_t> corners, std::span<const std::uint32_t> start, std::size_t point_count);
  // The same, reading the caller's arrays where they are (a one-shot computation on a large mesh:
  // nothing is copied; they must outlive the topology). Face f has the points
  // corners[start[f] .. start[f+1] - gap): gap 1 reads a coordIndex as it stands, each face
  // followed by its -1 (then start[faces] is one past the last face's -1, or two past its last
  // corner when the list does not end in -1). Corners are still numbered in face order without
  // the gaps (the corner numbering of the other constructors and of every result).
  static MeshTopology borrowing(std::span<const std::int32_t> corners, std::span<const std::uint32_t> start,
                                std::size_t point_count, std::uint32_t gap = 0);
  // The same from a list of polygons (splitFaces of a coordIndex).
  MeshTopology(const std::vector<std::vector<std::int32_t>>& faces, std::size_t point_count);

  bool valid() const;
  std::size_t pointCount() const;
  std::size_t faceCount() const;
  std::size_t cornerCount() const;
  // Faces OpenMesh's half-edge structure could only hold on vertex copies (non-manifold or
  // inconsistently wound), as a count, built on the first call: they still get correct normals
  // (a face counts at each of its points, whatever its neighbours).
  std::size_t detachedFaces() const;

  // Clause 6.23 creaseAngle: one normal per corner, in face order. A corner of face f at point v
  // averages, weighted by area, the normals of the faces around v whose angle to f is below the
  // crease angle (radians); a face touching v twice counts once. ccw FALSE flips every normal.
  // A degenerate face takes its neighbours' normal at that point, else +Z. `points` must have
  // pointCount() entries. Allocates only when `out` is smaller than cornerCount().
  void cornerNormals(std::span<const Vec3> points, float crease_angle, bool ccw, std::vector<Vec3>& out) const;
  // The same normals, each distinct one of a point stored once: `slot` gets one entry per corner,
  // an index into `normals`, which holds, point by point (in point order), the bit-distinct
  // normals of that point's corners. normals[slot[c]] is bit for bit what cornerNormals gives for
  // corner c, and two corners of one point share a slot exactly when their normals are equal bit
  // for bit. Why: a large smooth mesh has one normal per point, not per corner (a 2-million-quad
  // grid: 101 MB of per-corner normals, against 34 MB of slots and 25 MB of normals).
  // The faces' unit normals are not kept (each is computed again where it is needed, bit for bit
  // the same): 12 bytes a face less, at the peak of a large scene mesh's build.
  void cornerNormalSlots(PointSpan points, float crease_angle, bool ccw, std::vector<Vec3>& normals,
                         std::vector<std::uint32_t>& slot) const;

  // Connectivity problems (an edge table over the faces as given: OpenMesh refuses exactly the
  // faces these checks must name, so they do not run on its half-edges).
  TopologyIssues check() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Newell's vector of the polygon `face` (indices into `points`): its normal scaled by twice its
// area (exact for planar polygons, robust for slightly non-planar ones), for the winding as given.
Vec3 newellVector(std::span<const Vec3> points, std::span<const std::int32_t> face);

// One normal per corner with no smoothing (normalPerVertex FALSE, or creaseAngle 0 without
// adjacency): each face's unit Newell normal, flipped for ccw FALSE; +Z for a degenerate face.
// `gap` as in MeshTopology::borrowing; `out` has one normal per corner, without the gaps.
void flatCornerNormals(PointSpan points, std::span<const std::int32_t> corners, std::span<const std::uint32_t> start,
                       bool ccw, std::vector<Vec3>& out, std::uint32_t gap = 0);

}  // namespace iface
