// Uniform subdivision on OpenMesh (Tools/Subdivider/Uniform): LoopT and CatmullClarkT do the
// geometry; this file tracks what each refined vertex and corner is made of, so that attributes
// can follow and every pose is refined identically.
#include "iface/geom/subdivide.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/CatmullClarkT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include <algorithm>
#include <vector>

#include "iface/geom/mesh.h"

namespace iface {

namespace {

// Double-precision points: several levels of averaging in float would put rounding noise into
// the expressions' deltas (the difference of two refined faces).
struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using TriMeshD = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;
using PolyMeshD = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

}  // namespace

struct Subdivision::Impl {
  SubdivisionScheme scheme = SubdivisionScheme::kLoop;
  int levels = 0;
  std::size_t input_points = 0;
  // Level-0 faces as given to OpenMesh (Loop: the triangulation) and the input face of each.
  std::vector<std::vector<std::uint32_t>> base_faces;
  SubdividedTopology topo;

  template <class Mesh>
  bool addFaces(Mesh& m, std::span<const Vec3> points, std::string* error) const {
    for (const Vec3& p : points) m.add_vertex(typename Mesh::Point(p.x, p.y, p.z));
    std::vector<typename Mesh::VertexHandle> vh;
    for (std::size_t f = 0; f < base_faces.size(); ++f) {
      vh.clear();
      for (std::uint32_t v : base_faces[f]) {
        for (const auto& h : vh)
          if (h.idx() == static_cast<int>(v)) {
            if (error) *error = "face " + std::to_string(f) + " uses point " + std::to_string(v) + " twice";
            return false;
          }
        vh.push_back(typename Mesh::VertexHandle(static_cast<int>(v)));
      }
      if (!m.add_face(vh).is_valid()) {
        if (error)
          *error = "face " + std::to_string(f) +
                   " cannot be attached (an edge of more than two faces, separate fans meeting at a point, or winding "
                   "that disagrees with a neighbour)";
        return false;
      }
    }
    return true;
  }

  template <class Mesh, class Subdivider>
  bool track(std::span<const Vec3> points, const std::vector<std::uint32_t>& base_root,
             const std::vector<std::vector<std::vector<float>>>& base_weights, std::string* error) {
    Mesh m;
    if (!addFaces(m, points, error)) return false;
    // The current level's faces: their root, and per corner (vertex, weights over the root's
    // corners).
    struct Face {
      std::uint32_t root;
      std::vector<std::uint32_t> vertex;
      std::vector<std::vector<float>> weight;
    };
    std::vector<Face> faces(base_faces.size());
    for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = {base_root[f], base_faces[f], base_weights[f]};
    Subdivider sub;
    sub.attach(m);
    for (int level = 0; level < levels; ++level) {
      const std::size_t nv = m.n_vertices(), ne = m.n_edges();
      // Before the level: each edge's end points and faces. The subdividers add one vertex per
      // edge, in edge order (index nv + e), then (Catmull-Clark) one per face, in face order
      // (index nv + ne + f): OpenMesh's LoopT/CatmullClarkT iterate the old edges and faces in
      // index order and append.
      std::vector<std::array<std::uint32_t, 2>> edge_points(ne);
      std::vector<std::array<int, 2>> edge_faces(ne);
      for (auto e : m.edges()) {
        auto h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
        edge_points[static_cast<std::size_t>(e.idx())] = {static_cast<std::uint32_t>(m.to_vertex_handle(h0).idx()),
                                                          static_cast<std::uint32_t>(m.to_vertex_handle(h1).idx())};
        edge_faces[static_cast<std::size_t>(e.idx())] = {m.face_handle(h0).idx(), m.face_handle(h1).idx()};
      }
      sub(1);
      std::vector<Face> next;
      next.reserve(m.n_faces());
      for (auto fh : m.faces()) {
        Face nf;
        for (auto v : m.fv_range(fh)) nf.vertex.push_back(static_cast<std::uint32_t>(v.idx()));
        // The parent: the face whose new vertex this face has (Catmull-Clark), or the face shared
        // by the edges of its edge vertices (Loop: every child triangle has at least two).
        int parent = -1;
        std::vector<int> candidates;
        bool first_edge = true;
        for (std::uint32_t u : nf.vertex) {
          if (u >= nv + ne) {
            parent = static_cast<int>(u - nv - ne);
            break;
          }
          if (u < nv) continue;
          const auto& ef = edge_faces[u - nv];
          if (first_edge) {
            for (int g : ef)
              if (g >= 0) candidates.push_back(g);
            first_edge = false;
          } else {
            std::erase_if(candidates, [&](int g) { return g != ef[0] && g != ef[1]; });
          }
        }
        if (parent < 0 && !candidates.empty()) parent = candidates.front();
        if (parent < 0 || static_cast<std::size_t>(parent) >= faces.size()) {
          if (error) *error = "OpenMesh's subdivider produced a face with no parent (unexpected vertex order)";
          return false;
        }
        const Face& p = faces[static_cast<std::size_t>(parent)];
        nf.root = p.root;
        const std::size_t width = p.weight.empty() ? 0 : p.weight[0].size();
        auto weightOf = [&](std::uint32_t v) -> const std::vector<float>* {
          for (std::size_t k = 0; k < p.vertex.size(); ++k)
            if (p.vertex[k] == v) return &p.weight[k];
          return nullptr;
        };
        for (std::uint32_t u : nf.vertex) {
          std::vector<float> w(width, 0.0f);
          if (u < nv) {
            if (const auto* pw = weightOf(u)) w = *pw;
          } else if (u < nv + ne) {
            for (std::uint32_t end : edge_points[u - nv])
              if (const auto* pw = weightOf(end))
                for (std::size_t i = 0; i < width; ++i) w[i] += 0.5f * (*pw)[i];
          } else {
            const float share = 1.0f / static_cast<float>(p.vertex.size());
            for (const auto& pw : p.weight)
              for (std::size_t i = 0; i < width; ++i) w[i] += share * pw[i];
          }
          nf.weight.push_back(std::move(w));
        }
        next.push_back(std::move(nf));
      }
      faces = std::move(next);
    }
    sub.detach();
    topo = {};
    topo.point_count = m.n_vertices();
    for (const Face& f : faces) {
      for (std::size_t k = 0; k < f.vertex.size(); ++k) {
        topo.corners.push_back(static_cast<std::int32_t>(f.vertex[k]));
        topo.weight_start.push_back(static_cast<std::uint32_t>(topo.weights.size()));
        topo.weights.insert(topo.weights.end(), f.weight[k].begin(), f.weight[k].end());
      }
      topo.start.push_back(static_cast<std::uint32_t>(topo.corners.size()));
      topo.root.push_back(f.root);
    }
    return true;
  }

  template <class Mesh, class Subdivider>
  std::vector<Vec3> run(std::span<const Vec3> points) const {
    Mesh m;
    std::vector<Vec3> out;
    if (!addFaces(m, points, nullptr)) return out;
    Subdivider sub;
    sub.attach(m);
    sub(static_cast<std::size_t>(levels));
    sub.detach();
    out.reserve(m.n_vertices());
    for (auto v : m.vertices()) {
      const auto& p = m.point(v);
      out.push_back({static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
    }
    return out;
  }
};

Subdivision::Subdivision() : impl_(std::make_unique<Impl>()) {}
Subdivision::~Subdivision() = default;
Subdivision::Subdivision(Subdivision&&) noexcept = default;
Subdivision& Subdivision::operator=(Subdivision&&) noexcept = default;

Result<void> Subdivision::build(std::span<const std::int32_t> corners, std::span<const std::uint32_t> start,
                                std::span<const Vec3> points, bool convex, SubdivisionScheme scheme, int levels) {
  std::string message;
  std::string* error = &message;
  static const bool quiet = [] {  // refusals are reported through the result instead
    omerr().disable();
    return true;
  }();
  (void)quiet;
  Impl& d = *impl_;
  d = Impl{};
  d.scheme = scheme;
  d.levels = levels;
  d.input_points = points.size();
  std::vector<std::uint32_t> root;
  std::vector<std::vector<std::vector<float>>> weights;  // per level-0 face, per corner
  for (std::size_t f = 0; f + 1 < start.size(); ++f) {
    const std::size_t n = start[f + 1] - start[f];
    std::vector<std::uint32_t> poly;
    for (std::size_t k = 0; k < n; ++k) {
      std::int32_t v = corners[start[f] + k];
      if (v < 0 || static_cast<std::size_t>(v) >= points.size()) {
        return Result<void>::failure("face " + std::to_string(f) + " has an index past the points");
      }
      poly.push_back(static_cast<std::uint32_t>(v));
    }
    auto one_hot = [n](std::size_t k) {
      std::vector<float> w(n, 0.0f);
      w[k] = 1.0f;
      return w;
    };
    if (scheme == SubdivisionScheme::kLoop && n > 3) {
      std::vector<Vec3> pts;
      for (std::uint32_t v : poly) pts.push_back(points[v]);
      for (const auto& t : triangulatePolygon(pts, convex)) {
        d.base_faces.push_back({poly[t[0]], poly[t[1]], poly[t[2]]});
        root.push_back(static_cast<std::uint32_t>(f));
        weights.push_back({one_hot(t[0]), one_hot(t[1]), one_hot(t[2])});
      }
    } else {
      d.base_faces.push_back(poly);
      root.push_back(static_cast<std::uint32_t>(f));
      std::vector<std::vector<float>> w;
      for (std::size_t k = 0; k < n; ++k) w.push_back(one_hot(k));
      weights.push_back(std::move(w));
    }
  }
  bool ok = scheme == SubdivisionScheme::kLoop
                ? d.track<TriMeshD, OpenMesh::Subdivider::Uniform::LoopT<TriMeshD>>(points, root, weights, error)
                : d.track<PolyMeshD, OpenMesh::Subdivider::Uniform::CatmullClarkT<PolyMeshD>>(points, root, weights, error);
  if (!ok && error && !error->empty() && d.scheme == SubdivisionScheme::kLoop && error->rfind("face ", 0) == 0) {
    // Name the input face, not the triangle.
    std::size_t tri = std::stoul(error->substr(5));
    if (tri < root.size()) *error = "face " + std::to_string(root[tri]) + error->substr(error->find(' ', 5));
  }
  if (!ok) return Result<void>::failure(message.empty() ? "the faces could not be subdivided" : message);
  return Result<void>::success();
}

const SubdividedTopology& Subdivision::topology() const { return impl_->topo; }

std::vector<Vec3> Subdivision::apply(std::span<const Vec3> points) const {
  const Impl& d = *impl_;
  if (points.size() != d.input_points) return {};
  return d.scheme == SubdivisionScheme::kLoop
             ? d.run<TriMeshD, OpenMesh::Subdivider::Uniform::LoopT<TriMeshD>>(points)
             : d.run<PolyMeshD, OpenMesh::Subdivider::Uniform::CatmullClarkT<PolyMeshD>>(points);
}

}  // namespace iface
