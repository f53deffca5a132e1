// Uniform subdivision of polygon meshes with OpenMesh's subdividers (Loop 1987 for triangles,
// Catmull-Clark 1978 for polygons), with the connectivity worked out once so that every pose of a
// face (the canonical face and each expression) goes through the same subdivision.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "iface/base/math.h"
#include "iface/base/result.h"

namespace iface {

enum class SubdivisionScheme { kLoop, kCatmullClark };

// The refined connectivity and what each refined corner is made of.
struct SubdividedTopology {
  std::size_t point_count = 0;           // refined points
  std::vector<std::int32_t> corners;     // refined faces, flat: face f is corners[start[f] .. start[f+1])
  std::vector<std::uint32_t> start{0};
  std::vector<std::uint32_t> root;       // per refined face: the input face it lies in
  // Per refined corner: weights over the corners of its root face (root_size entries each, in the
  // input face's corner order), for attributes that are interpolated linearly across a face
  // (colours, texture coordinates): corner c's weights are weights[weight_start[c] ..).
  std::vector<std::uint32_t> weight_start;
  std::vector<float> weights;
};

class Subdivision {
 public:
  Subdivision();
  ~Subdivision();
  Subdivision(Subdivision&&) noexcept;
  Subdivision& operator=(Subdivision&&) noexcept;

  // Works out `levels` levels of `scheme` for the faces (flat, as in MeshTopology) over `points`.
  // Loop needs triangles: polygons are triangulated first (with `points`, fanned when convex, ear
  // clipping otherwise; clause 6.23 convex), the same triangulation for every later apply(). Fails
  // when OpenMesh cannot hold the faces (an edge of more than two faces, a vertex where separate
  // fans meet, winding that disagrees between neighbours, a repeated corner): the message names
  // the first such face.
  Result<void> build(std::span<const std::int32_t> corners, std::span<const std::uint32_t> start,
                     std::span<const Vec3> points, bool convex, SubdivisionScheme scheme, int levels);

  const SubdividedTopology& topology() const;

  // The refined points for a pose of the input (same count as the input points): OpenMesh's
  // subdivider run on the same connectivity, so point i of every pose is the same refined vertex.
  std::vector<Vec3> apply(std::span<const Vec3> points) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iface
