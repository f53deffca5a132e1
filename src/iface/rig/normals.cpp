#include "iface/rig/normals.h"

#include <algorithm>
#include <cstring>

#include "iface/geom/topology.h"

namespace iface {

namespace {

// Topologies by the content of the coordIndex they were built from (and the point count), so
// every pose of a mesh, in every caller, reuses one adjacency (issue: rebuilding it per pose was
// most of a bake). Keyed by content, not by node address, so an entry can never go stale. Per
// thread, so callers on several threads need no lock. Unit: entries.
constexpr std::size_t kTopologyCacheEntries = 32;

struct CachedTopology {
  std::vector<std::int32_t> coord_index;
  std::size_t point_count = 0;
  std::shared_ptr<const MeshTopology> topology;
};

std::shared_ptr<const MeshTopology> lookUp(const std::vector<std::int32_t>& ci, std::size_t point_count) {
  thread_local std::vector<CachedTopology> cache;  // most recently used last
  for (std::size_t i = cache.size(); i-- > 0;) {
    CachedTopology& c = cache[i];
    if (c.point_count != point_count || c.coord_index.size() != ci.size()) continue;
    if (!ci.empty() && std::memcmp(c.coord_index.data(), ci.data(), ci.size() * sizeof(std::int32_t)) != 0) continue;
    std::shared_ptr<const MeshTopology> t = c.topology;
    if (i + 1 != cache.size()) std::rotate(cache.begin() + static_cast<std::ptrdiff_t>(i), cache.begin() + static_cast<std::ptrdiff_t>(i) + 1, cache.end());
    return t;
  }
  // Faces as splitFaces gives them (fewer than 3 corners dropped), flat.
  std::vector<std::int32_t> corners;
  std::vector<std::uint32_t> start{0};
  corners.reserve(ci.size());
  std::size_t begin = 0;
  for (std::size_t i = 0; i <= ci.size(); ++i) {
    if (i < ci.size() && ci[i] >= 0) {
      corners.push_back(ci[i]);
      continue;
    }
    if (corners.size() - begin >= 3) start.push_back(static_cast<std::uint32_t>(corners.size()));
    else corners.resize(begin);
    begin = corners.size();
  }
  auto t = std::make_shared<const MeshTopology>(std::span<const std::int32_t>(corners), std::span<const std::uint32_t>(start), point_count);
  if (cache.size() >= kTopologyCacheEntries) cache.erase(cache.begin());
  cache.push_back({ci, point_count, t});
  return t;
}

}  // namespace

std::shared_ptr<const MeshTopology> faceSetTopology(const Node& ifs, std::size_t point_count) {
  return lookUp(ifs.value("coordIndex").ints(), point_count);
}

std::vector<Vec3> cornerNormals(const Node& ifs, const std::vector<Vec3>& points) {
  std::shared_ptr<const MeshTopology> topo = faceSetTopology(ifs, points.size());
  if (!topo->valid()) return {};  // an index past the points
  const bool ccw = ifs.value("ccw").asBool();
  std::vector<Vec3> out;
  if (!ifs.value("normalPerVertex").asBool()) {
    // One normal per face: the same rule buildIndexedFaceSet applies.
    thread_local std::vector<std::int32_t> corners;
    thread_local std::vector<std::uint32_t> start;
    corners.clear();
    start.assign(1, 0);
    const auto& ci = ifs.value("coordIndex").ints();
    std::size_t begin = 0;
    for (std::size_t i = 0; i <= ci.size(); ++i) {
      if (i < ci.size() && ci[i] >= 0) {
        corners.push_back(ci[i]);
        continue;
      }
      if (corners.size() - begin >= 3) start.push_back(static_cast<std::uint32_t>(corners.size()));
      else corners.resize(begin);
      begin = corners.size();
    }
    flatCornerNormals(points, corners, start, ccw, out);
    return out;
  }
  topo->cornerNormals(points, ifs.value("creaseAngle").asFloat(), ccw, out);
  return out;
}

std::vector<Vec3> posedVertexNormals(const Node& ifs, const TriMesh& base, const std::vector<Vec3>& points) {
  std::vector<Vec3> corner = cornerNormals(ifs, points);
  if (corner.size() != base.corner_vertex.size()) return base.normals;
  // A vertex is the corners that had one normal in the canonical mesh. While they still agree the
  // vertex takes that normal exactly (so an unmoved vertex reproduces base.normals bit for bit);
  // once a pose pulls them apart it takes their average.
  std::vector<Vec3> out(base.positions.size());
  std::vector<Vec3> sum(base.positions.size());
  std::vector<std::uint8_t> state(base.positions.size(), 0);  // 0 unseen, 1 all equal, 2 differ
  for (std::size_t c = 0; c < corner.size(); ++c) {
    const std::uint32_t v = base.corner_vertex[c];
    sum[v] += corner[c];
    if (state[v] == 0) {
      out[v] = corner[c];
      state[v] = 1;
    } else if (state[v] == 1 && std::memcmp(&out[v], &corner[c], sizeof(Vec3)) != 0) {
      state[v] = 2;
    }
  }
  for (std::size_t v = 0; v < out.size(); ++v) {
    if (state[v] == 1) continue;
    Vec3 n = normalize(sum[v]);
    out[v] = length(n) > 0 ? n : base.normals[v];
  }
  return out;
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
