// Mesh connectivity built once per topology (the faces around each point); crease normals per
// pose from it (clause 6.23 creaseAngle); topology checks on an edge table; OpenMesh's half-edges
// for the count of faces it cannot hold.
#include "iface/geom/topology.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <cstring>
#include <functional>
#include <thread>

namespace iface {

namespace {

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

// Newell's method: the polygon's normal scaled by twice its area (exact for planar polygons,
// robust for slightly non-planar ones).
template <class Points>
Vec3 newell(const Points& pts, const std::int32_t* face, std::size_t n) {
  Vec3 nrm;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = pts[static_cast<std::size_t>(face[i])];
    const Vec3 b = pts[static_cast<std::size_t>(face[(i + 1) % n])];
    nrm.x += (a.y - b.y) * (a.z + b.z);
    nrm.y += (a.z - b.z) * (a.x + b.x);
    nrm.z += (a.x - b.x) * (a.y + b.y);
  }
  return nrm;
}

}  // namespace

Vec3 newellVector(std::span<const Vec3> points, std::span<const std::int32_t> face) {
  return newell(points, face.data(), face.size());
}

struct MeshTopology::Impl {
  // The faces: own_* when copied, else the caller's arrays (borrowing). Face f has the points
  // corners[start[f] .. end(f)); `gap` entries (a coordIndex's -1) follow each face.
  std::vector<std::int32_t> own_corners;
  std::vector<std::uint32_t> own_start{0};
  std::span<const std::int32_t> corners;
  std::span<const std::uint32_t> start{own_start};
  std::uint32_t gap = 0;
  std::size_t point_count = 0;
  bool valid = true;
  // The faces around each point (compressed rows, each row sorted and without repeats): what the
  // per-pose loop needs. Read straight off the corner lists: a face is around each of its points,
  // manifold or not, so no half-edge structure is needed (building OpenMesh's was most of the
  // time of a many-shape conversion: docs/architecture.md).
  std::vector<std::uint32_t> row;
  std::vector<std::uint32_t> around;
  // Faces OpenMesh's half-edges cannot hold, counted on first request (detachedFaces()).
  mutable std::once_flag detached_once;
  mutable std::size_t detached = 0;

  std::size_t faceCount() const { return start.size() - 1; }
  std::size_t end(std::size_t f) const { return start[f + 1] - gap; }
  // The number of face f's first corner, counted without the gaps.
  std::size_t first(std::size_t f) const { return start[f] - f * gap; }
  std::size_t cornerCount() const { return start.back() - faceCount() * gap; }

  // Own copies of the faces.
  void own(std::vector<std::int32_t>&& c, std::vector<std::uint32_t>&& s) {
    own_corners = std::move(c);
    own_start = std::move(s);
    corners = own_corners;
    start = own_start;
    gap = 0;
  }

  void build() {
    const std::size_t nf = faceCount();
    // Every face has 3 corners or more, inside the list.
    if (start.empty() || start.front() != 0 || (nf > 0 && (start.back() < gap || start.back() - gap > corners.size())))
      valid = false;
    for (std::size_t f = 0; valid && f < nf; ++f)
      if (start[f + 1] < start[f] + 3 + gap) valid = false;
    for (std::size_t f = 0; valid && f < nf; ++f)
      for (std::size_t k = start[f]; k < end(f); ++k)
        if (corners[k] < 0 || static_cast<std::size_t>(corners[k]) >= point_count) valid = false;
    if (!valid) return;
    // Counting pass, then filling in face order: each row comes out sorted. A face that touches
    // a point twice is counted once: it would be the row's last entry so far.
    constexpr std::uint32_t kNone = ~0u;
    std::vector<std::uint32_t> last(point_count, kNone);
    row.assign(point_count + 1, 0);
    for (std::size_t f = 0; f < nf; ++f)
      for (std::size_t k = start[f]; k < end(f); ++k) {
        auto p = static_cast<std::size_t>(corners[k]);
        if (last[p] == f) continue;
        last[p] = static_cast<std::uint32_t>(f);
        ++row[p + 1];
      }
    for (std::size_t i = 1; i < row.size(); ++i) row[i] += row[i - 1];
    around.resize(row.back());
    std::vector<std::uint32_t> fill(row.begin(), row.end() - 1);
    std::fill(last.begin(), last.end(), kNone);
    for (std::size_t f = 0; f < nf; ++f)
      for (std::size_t k = start[f]; k < end(f); ++k) {
        auto p = static_cast<std::size_t>(corners[k]);
        if (last[p] == f) continue;
        last[p] = static_cast<std::uint32_t>(f);
        around[fill[p]++] = static_cast<std::uint32_t>(f);
      }
  }

  // The faces OpenMesh can only attach to copies of their vertices (non-manifold or
  // inconsistently wound, a repeated corner), as its own importer does.
  std::size_t countDetached() const {
    std::call_once(detached_once, [&] {
      if (!valid) return;
      // OpenMesh reports a face it cannot add ("complex edge") on its error stream; here that is
      // an expected outcome, so the stream stays quiet.
      static const bool quiet = [] {
        omerr().disable();
        return true;
      }();
      (void)quiet;
      const std::size_t nf = faceCount();
      PolyMesh mesh;
      mesh.reserve(point_count, cornerCount(), nf);
      for (std::size_t p = 0; p < point_count; ++p) mesh.add_vertex(PolyMesh::Point(0, 0, 0));
      std::vector<PolyMesh::VertexHandle> vh;
      for (std::size_t f = 0; f < nf; ++f) {
        const std::int32_t* face = corners.data() + start[f];
        const std::size_t n = end(f) - start[f];
        vh.clear();
        bool repeats = false;
        for (std::size_t k = 0; k < n; ++k) {
          for (std::size_t j = 0; j < k; ++j) repeats = repeats || face[j] == face[k];
          vh.push_back(PolyMesh::VertexHandle(face[k]));
        }
        PolyMesh::FaceHandle h = repeats ? PolyMesh::FaceHandle() : mesh.add_face(vh);
        if (!h.is_valid()) {
          for (std::size_t k = 0; k < n; ++k) vh[k] = mesh.add_vertex(PolyMesh::Point(0, 0, 0));
          mesh.add_face(vh);
          ++detached;
        }
      }
    });
    return detached;
  }
};

MeshTopology::MeshTopology() : impl_(std::make_unique<Impl>()) { impl_->valid = false; }
MeshTopology::~MeshTopology() = default;
MeshTopology::MeshTopology(MeshTopology&&) noexcept = default;
MeshTopology& MeshTopology::operator=(MeshTopology&&) noexcept = default;

MeshTopology::MeshTopology(std::span<const std::int32_t> corners, std::span<const std::uint32_t> start,
                           std::size_t point_count)
    : impl_(std::make_unique<Impl>()) {
  if (start.empty() || start.front() != 0 || start.back() != corners.size()) {
    impl_->valid = false;
    return;
  }
  impl_->own({corners.begin(), corners.end()}, {start.begin(), start.end()});
  impl_->point_count = point_count;
  impl_->build();
}

MeshTopology MeshTopology::borrowing(std::span<const std::int32_t> corners, std::span<const std::uint32_t> start,
                                     std::size_t point_count, std::uint32_t gap) {
  MeshTopology t;
  t.impl_->valid = true;
  t.impl_->corners = corners;
  t.impl_->start = start;
  t.impl_->gap = gap;
  t.impl_->point_count = point_count;
  t.impl_->build();
  if (!t.impl_->valid) t.impl_->own({}, {0});
  return t;
}

MeshTopology::MeshTopology(const std::vector<std::vector<std::int32_t>>& faces, std::size_t point_count)
    : impl_(std::make_unique<Impl>()) {
  std::vector<std::int32_t> corners;
  std::vector<std::uint32_t> start{0};
  for (const auto& f : faces) {
    corners.insert(corners.end(), f.begin(), f.end());
    start.push_back(static_cast<std::uint32_t>(corners.size()));
  }
  impl_->own(std::move(corners), std::move(start));
  impl_->point_count = point_count;
  impl_->build();
}

bool MeshTopology::valid() const { return impl_->valid; }
std::size_t MeshTopology::pointCount() const { return impl_->point_count; }
std::size_t MeshTopology::faceCount() const { return impl_->faceCount(); }
std::size_t MeshTopology::cornerCount() const { return impl_->cornerCount(); }
std::size_t MeshTopology::detachedFaces() const { return impl_->countDetached(); }

namespace {

// Clause 6.23: the normal of face f's corner at point v. It averages, weighted by area (fn: half
// the Newell vectors; unit(g): face g's unit vector), the faces around v (row, around: the
// topology's rows) within the crease angle of f; a degenerate face takes its neighbours' normal,
// else +Z.
template <class Unit>
inline __attribute__((always_inline)) Vec3 creaseCornerNormal(const std::uint32_t* row, const std::uint32_t* around,
                                                              const Vec3* fn, const Unit& unit, float cos_crease,
                                                              std::uint32_t f, std::size_t v) {
  Vec3 sum;
  const Vec3 uf = unit(f);
  for (std::uint32_t i = row[v]; i < row[v + 1]; ++i) {
    const std::uint32_t g = around[i];
    if (g == f || dot(uf, unit(g)) > cos_crease) sum += fn[g];
  }
  Vec3 n = normalize(sum);
  if (length(n) == 0) n = uf;
  if (length(n) == 0) {
    Vec3 all;
    for (std::uint32_t i = row[v]; i < row[v + 1]; ++i) all += fn[around[i]];
    n = length(all) > 0 ? normalize(all) : Vec3{0, 0, 1};
  }
  return n;
}

// Each face's area vector (half its Newell vector: the weight clause 6.23 leaves open, chosen so
// a large face counts more than a sliver next to it; flipped for ccw FALSE), and its unit vector
// when face_u is given.
template <class Points>
void faceAreaNormals(const Points& points, std::span<const std::int32_t> corners, std::span<const std::uint32_t> start,
                     std::uint32_t gap, bool ccw, std::vector<Vec3>& face_n, std::vector<Vec3>* face_u) {
  const std::size_t nf = start.size() - 1;
  face_n.resize(nf);
  if (face_u) face_u->resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    face_n[f] = newell(points, corners.data() + start[f], start[f + 1] - gap - start[f]) * (ccw ? 0.5f : -0.5f);
    if (face_u) (*face_u)[f] = normalize(face_n[f]);
  }
}

}  // namespace

void MeshTopology::cornerNormals(std::span<const Vec3> points, float crease_angle, bool ccw,
                                 std::vector<Vec3>& out) const {
  const Impl& t = *impl_;
  const std::size_t nf = t.faceCount();
  out.resize(t.cornerCount());
  if (!t.valid || points.size() < t.point_count) {
    std::fill(out.begin(), out.end(), Vec3{0, 0, 1});
    return;
  }
  thread_local std::vector<Vec3> face_n, face_u;
  faceAreaNormals(points, t.corners, t.start, t.gap, ccw, face_n, &face_u);
  const Vec3* fn = face_n.data();
  const Vec3* fu = face_u.data();
  const auto unit = [fu](std::uint32_t g) { return fu[g]; };
  const float cos_crease = std::cos(crease_angle);
  auto corners = [&, fn](std::size_t f_begin, std::size_t f_end) {
    for (std::size_t f = f_begin; f < f_end; ++f) {
      std::size_t c = t.first(f);
      for (std::size_t k = t.start[f]; k < t.end(f); ++k, ++c)
        out[c] = creaseCornerNormal(t.row.data(), t.around.data(), fn, unit, cos_crease, static_cast<std::uint32_t>(f),
                                    static_cast<std::size_t>(t.corners[k]));
    }
  };
  // Large meshes take both halves at once (each corner's normal depends only on shared,
  // read-only data). Unit of the threshold: faces.
  constexpr std::size_t kParallelFaces = 50000;
  if (nf >= kParallelFaces && std::thread::hardware_concurrency() > 1) {
    std::thread second(corners, nf / 2, nf);
    corners(0, nf / 2);
    second.join();
  } else {
    corners(0, nf);
  }
  // The per-face scratch is kept for the next pose of a mesh of rig size; a large mesh's (24
  // bytes a face) is given back rather than held for the rest of the process.
  constexpr std::size_t kKeptScratchFaces = 65536;  // Unit: faces
  if (face_n.capacity() > kKeptScratchFaces) {
    std::vector<Vec3>().swap(face_n);
    std::vector<Vec3>().swap(face_u);
  }
}

void MeshTopology::cornerNormalSlots(PointSpan points, float crease_angle, bool ccw, std::vector<Vec3>& normals,
                                     std::vector<std::uint32_t>& slot) const {
  const Impl& t = *impl_;
  const std::size_t nf = t.faceCount();
  slot.assign(t.cornerCount(), 0);
  normals.clear();
  if (!t.valid || points.size() < t.point_count) {
    if (!slot.empty()) normals.push_back(Vec3{0, 0, 1});
    return;
  }
  std::vector<Vec3> face_n;
  faceAreaNormals(points, t.corners, t.start, t.gap, ccw, face_n, nullptr);
  const Vec3* fn = face_n.data();
  const auto unit = [fn](std::uint32_t g) { return normalize(fn[g]); };
  const float cos_crease = std::cos(crease_angle);
  // Point by point: the normal of each face around the point at that point (the arithmetic of
  // cornerNormals, in the same order), kept once per distinct value, and written to the slots of
  // that face's corners there.
  auto points_range = [&, fn](std::size_t v_begin, std::size_t v_end, std::vector<Vec3>& out) {
    std::uint32_t first = 0;  // this point's first slot in `out`
    for (std::size_t v = v_begin; v < v_end; ++v) {
      first = static_cast<std::uint32_t>(out.size());
      for (std::uint32_t j = t.row[v]; j < t.row[v + 1]; ++j) {
        const std::uint32_t f = t.around[j];
        const Vec3 n = creaseCornerNormal(t.row.data(), t.around.data(), fn, unit, cos_crease, f, v);
        auto s = static_cast<std::uint32_t>(out.size());
        for (std::uint32_t k = first; k < out.size(); ++k)
          if (std::memcmp(&out[k], &n, sizeof n) == 0) {
            s = k;
            break;
          }
        if (s == out.size()) out.push_back(n);
        std::size_t c = t.first(f);
        for (std::size_t k = t.start[f]; k < t.end(f); ++k, ++c)
          if (static_cast<std::size_t>(t.corners[k]) == v) slot[c] = s;
      }
    }
  };
  // Large meshes take both halves of the points at once (each point's slots depend only on
  // shared, read-only data; the second half's are numbered after the first's). Unit: faces.
  constexpr std::size_t kParallelFaces = 50000;
  const std::size_t np = t.point_count;
  // At most one slot per face around each point: reserved so, the lists never regrow (a regrowth
  // holds the old and the new list at once; untouched reserved memory costs no pages).
  normals.reserve(t.row[np]);
  if (nf >= kParallelFaces && std::thread::hardware_concurrency() > 1) {
    const std::size_t mid = np / 2;
    std::vector<Vec3> second_normals;
    second_normals.reserve(t.row[np] - t.row[mid]);
    std::thread second(points_range, mid, np, std::ref(second_normals));
    points_range(0, mid, normals);
    second.join();
    // The faces' vectors are done with: not held while the halves are joined.
    std::vector<Vec3>().swap(face_n);
    const auto offset = static_cast<std::uint32_t>(normals.size());
    for (std::size_t f = 0; f < nf; ++f) {
      std::size_t c = t.first(f);
      for (std::size_t k = t.start[f]; k < t.end(f); ++k, ++c)
        if (static_cast<std::size_t>(t.corners[k]) >= mid) slot[c] += offset;
    }
    normals.insert(normals.end(), second_normals.begin(), second_normals.end());
  } else {
    points_range(0, np, normals);
  }
}

TopologyIssues MeshTopology::check() const {
  const Impl& t = *impl_;
  TopologyIssues issues;
  if (!t.valid) return issues;
  const std::size_t nf = t.faceCount();
  // One record per polygon side: the undirected edge, the face, and whether the face walks it
  // from the smaller point to the larger.
  struct Side {
    std::uint64_t key;
    std::uint32_t face;
    std::uint32_t from;
    bool forward;
  };
  std::vector<Side> sides;
  sides.reserve(t.cornerCount());
  for (std::size_t f = 0; f < nf; ++f) {
    const auto b = static_cast<std::uint32_t>(t.start[f]), n = static_cast<std::uint32_t>(t.end(f) - b);
    for (std::uint32_t k = 0; k < n; ++k) {
      auto a = static_cast<std::uint32_t>(t.corners[b + k]), c = static_cast<std::uint32_t>(t.corners[b + (k + 1) % n]);
      if (a == c) continue;  // a repeated corner makes no edge
      std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, c)) << 32) | std::max(a, c);
      sides.push_back({key, static_cast<std::uint32_t>(f), a, a < c});
    }
  }
  std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  // Face adjacency through two-face edges: `flip` when both faces walk the edge the same way.
  struct Link {
    std::uint32_t other;
    bool flip;
  };
  std::vector<std::vector<Link>> links(nf);
  std::vector<char> on_bad_edge(nf, 0);
  struct Half {
    std::uint32_t from, to, face;
  };
  std::vector<Half> border;
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i;
    while (j < sides.size() && sides[j].key == sides[i].key) ++j;
    const std::size_t n = j - i;
    if (n == 1) {
      // The border runs the other way round from the face (so that loops go round the hole).
      const Side& s = sides[i];
      std::uint32_t a = static_cast<std::uint32_t>(s.key >> 32), c = static_cast<std::uint32_t>(s.key & 0xffffffffu);
      std::uint32_t to = s.from == a ? a : c, from = s.from == a ? c : a;
      border.push_back({from, to, s.face});
    } else if (n == 2) {
      const Side& x = sides[i];
      const Side& y = sides[i + 1];
      if (x.face != y.face) {
        links[x.face].push_back({y.face, x.forward == y.forward});
        links[y.face].push_back({x.face, x.forward == y.forward});
      }
    } else {
      issues.nonmanifold_edges.push_back({static_cast<std::uint32_t>(sides[i].key >> 32),
                                          static_cast<std::uint32_t>(sides[i].key & 0xffffffffu)});
      for (std::size_t k = i; k < j; ++k) on_bad_edge[sides[k].face] = 1;
    }
    i = j;
  }
  for (std::size_t f = 0; f < nf; ++f)
    if (on_bad_edge[f]) issues.nonmanifold_faces.push_back(static_cast<std::uint32_t>(f));

  // Orientation classes per connected piece (breadth first over two-face edges): a face's class
  // differs from its neighbour's across an edge both walk the same way.
  std::vector<int> cls(nf, -1);
  std::vector<std::uint32_t> queue, piece;
  for (std::size_t s = 0; s < nf; ++s) {
    if (cls[s] >= 0) continue;
    piece.clear();
    queue.assign(1, static_cast<std::uint32_t>(s));
    cls[s] = 0;
    std::size_t ones = 0;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      std::uint32_t f = queue[q];
      piece.push_back(f);
      ones += static_cast<std::size_t>(cls[f]);
      for (const Link& l : links[f])
        if (cls[l.other] < 0) {
          cls[l.other] = cls[f] ^ (l.flip ? 1 : 0);
          queue.push_back(l.other);
        }
    }
    // The minority is the flipped one; on a tie, the class without the piece's first face.
    const int flipped = 2 * ones <= piece.size() ? 1 : 0;
    for (std::uint32_t f : piece)
      if (cls[f] == flipped) issues.flipped_faces.push_back(f);
  }
  std::sort(issues.flipped_faces.begin(), issues.flipped_faces.end());

  // Boundary loops: follow border half-edges from point to point.
  std::sort(border.begin(), border.end(), [](const Half& x, const Half& y) { return x.from < y.from; });
  std::vector<char> used(border.size(), 0);
  auto next = [&](std::uint32_t from) -> std::size_t {
    auto it = std::lower_bound(border.begin(), border.end(), from, [](const Half& h, std::uint32_t v) { return h.from < v; });
    for (; it != border.end() && it->from == from; ++it) {
      std::size_t k = static_cast<std::size_t>(it - border.begin());
      if (!used[k]) return k;
    }
    return border.size();
  };
  for (std::size_t s = 0; s < border.size(); ++s) {
    if (used[s]) continue;
    TopologyIssues::Loop loop;
    std::size_t k = s;
    while (k < border.size()) {
      used[k] = 1;
      loop.points.push_back(border[k].from);
      loop.faces.push_back(border[k].face);
      if (border[k].to == border[s].from) {
        loop.closed = true;
        break;
      }
      k = next(border[k].to);
    }
    std::sort(loop.faces.begin(), loop.faces.end());
    loop.faces.erase(std::unique(loop.faces.begin(), loop.faces.end()), loop.faces.end());
    issues.boundary_loops.push_back(std::move(loop));
  }
  return issues;
}

void flatCornerNormals(PointSpan points, std::span<const std::int32_t> corners, std::span<const std::uint32_t> start,
                       bool ccw, std::vector<Vec3>& out, std::uint32_t gap) {
  const std::size_t nf = start.empty() ? 0 : start.size() - 1;
  out.resize(nf ? start.back() - nf * gap : 0);
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t n = start[f + 1] - gap - start[f];
    Vec3 v = normalize(newell(points, corners.data() + start[f], n) * (ccw ? 1.0f : -1.0f));
    if (length(v) == 0) v = {0, 0, 1};
    std::fill_n(out.begin() + static_cast<std::ptrdiff_t>(start[f] - f * gap), n, v);
  }
}

}  // namespace iface
