// Crease-angle normals computed on OpenMesh's half-edge structure (the rig recomputes posed
// normals this way; tests compare it with creaseNormals in ifs.cpp).
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cmath>

#include "iface/geom/mesh.h"

namespace iface {

namespace {
using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;
}

bool creaseNormalsOpenMesh(const std::vector<Vec3>& points, const std::vector<std::vector<std::int32_t>>& faces,
                           float crease_angle, bool ccw, std::vector<Vec3>& out) {
  // OpenMesh reports a face it cannot add ("complex edge") on its error stream; a refused mesh
  // is an expected outcome here (the caller falls back), so that stream stays quiet.
  static const bool quiet = [] {
    omerr().disable();
    return true;
  }();
  (void)quiet;
  out.clear();
  PolyMesh mesh;
  std::vector<PolyMesh::VertexHandle> vh;
  vh.reserve(points.size());
  for (const Vec3& p : points) vh.push_back(mesh.add_vertex(PolyMesh::Point(p.x, p.y, p.z)));
  std::vector<PolyMesh::FaceHandle> fh;
  fh.reserve(faces.size());
  for (const auto& f : faces) {
    std::vector<PolyMesh::VertexHandle> corners;
    corners.reserve(f.size());
    // OpenMesh wants counter-clockwise faces; a clockwise (ccw FALSE) face goes in reversed.
    if (ccw) {
      for (std::int32_t v : f) corners.push_back(vh[static_cast<std::size_t>(v)]);
    } else {
      for (auto it = f.rbegin(); it != f.rend(); ++it) corners.push_back(vh[static_cast<std::size_t>(*it)]);
    }
    PolyMesh::FaceHandle h = mesh.add_face(corners);
    if (!h.is_valid()) return false;  // non-manifold or inconsistently oriented
    fh.push_back(h);
  }
  // Face normals (Newell, as OpenMesh computes them for polygons) and areas (triangle fan).
  std::vector<Vec3> unit(faces.size()), weighted(faces.size());
  for (std::size_t i = 0; i < fh.size(); ++i) {
    PolyMesh::Normal n = mesh.calc_face_normal(fh[i]);
    unit[i] = Vec3(n[0], n[1], n[2]);
    // Signed fan area along the normal: exact for planar polygons, concave ones included.
    float area = 0;
    auto it = mesh.cfv_iter(fh[i]);
    PolyMesh::Point p0 = mesh.point(*it);
    ++it;
    PolyMesh::Point prev = mesh.point(*it);
    for (++it; it.is_valid(); ++it) {
      PolyMesh::Point cur = mesh.point(*it);
      area += OpenMesh::dot((prev - p0) % (cur - p0), n) * 0.5f;
      prev = cur;
    }
    weighted[i] = unit[i] * area;
  }
  const float cos_crease = std::cos(crease_angle);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (std::int32_t v : faces[f]) {
      Vec3 sum;
      for (auto vf = mesh.cvf_iter(vh[static_cast<std::size_t>(v)]); vf.is_valid(); ++vf) {
        std::size_t g = static_cast<std::size_t>(vf->idx());
        if (g == f || dot(unit[f], unit[g]) > cos_crease) sum += weighted[g];
      }
      Vec3 n = normalize(sum);
      out.push_back(length(n) > 0 ? n : unit[f]);
    }
  }
  return true;
}

}  // namespace iface
