#include "iface/rig/normals.h"

namespace iface {

std::vector<Vec3> cornerNormals(const Node& ifs, const std::vector<Vec3>& points) {
  auto faces = splitFaces(ifs.value("coordIndex").ints());
  for (auto& f : faces)
    for (std::int32_t v : f)
      if (v < 0 || static_cast<std::size_t>(v) >= points.size()) return {};
  float crease = ifs.value("creaseAngle").asFloat();
  bool ccw = ifs.value("ccw").asBool();
  if (!ifs.value("normalPerVertex").asBool()) crease = 0;  // one normal per face
  std::vector<Vec3> out;
  if (!creaseNormalsOpenMesh(points, faces, crease, ccw, out)) out = creaseNormals(points, faces, crease, ccw);
  return out;
}

std::vector<Vec3> posedVertexNormals(const Node& ifs, const TriMesh& base, const std::vector<Vec3>& points) {
  std::vector<Vec3> corner = cornerNormals(ifs, points);
  std::vector<Vec3> sum(base.positions.size());
  if (corner.size() != base.corner_vertex.size()) return base.normals;
  for (std::size_t c = 0; c < corner.size(); ++c) sum[base.corner_vertex[c]] += corner[c];
  for (std::size_t v = 0; v < sum.size(); ++v) {
    Vec3 n = normalize(sum[v]);
    sum[v] = length(n) > 0 ? n : base.normals[v];
  }
  return sum;
}

std::vector<Vec3> recomputeExplicitNormals(const Node& ifs, const std::vector<Vec3>& points) {
  const Node* normal = ifs.child("normal");
  if (!normal) return {};
  std::vector<Vec3> corner = cornerNormals(ifs, points);
  const auto& ci = ifs.value("coordIndex").ints();
  const auto& ni = ifs.value("normalIndex").ints();
  const bool npv = ifs.value("normalPerVertex").asBool();
  std::size_t count = normal->value("vector").elementCount();
  std::vector<Vec3> sum(count);
  // Walk the corners in the order splitFaces produces them, tracking coordIndex positions.
  std::size_t corner_i = 0, face_i = 0, start = 0;
  for (std::size_t i = 0; i <= ci.size(); ++i) {
    if (i < ci.size() && ci[i] >= 0) continue;
    std::size_t len = i - start;
    if (len >= 3) {
      for (std::size_t k = 0; k < len; ++k) {
        std::int64_t idx;
        if (npv) idx = ni.empty() ? ci[start + k] : (start + k < ni.size() ? ni[start + k] : -1);
        else idx = ni.empty() ? static_cast<std::int64_t>(face_i) : (face_i < ni.size() ? ni[face_i] : -1);
        if (idx >= 0 && static_cast<std::size_t>(idx) < count && corner_i < corner.size())
          sum[static_cast<std::size_t>(idx)] += corner[corner_i];
        ++corner_i;
      }
      ++face_i;
    }
    start = i + 1;
  }
  const auto& old = normal->value("vector").floats();
  for (std::size_t k = 0; k < count; ++k) {
    Vec3 n = normalize(sum[k]);
    sum[k] = length(n) > 0 ? n : Vec3(old[3 * k], old[3 * k + 1], old[3 * k + 2]);
  }
  return sum;
}

}  // namespace iface
