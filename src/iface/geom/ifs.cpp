// IndexedFaceSet to triangles (clause 6.23), crease-angle normals and polygon triangulation.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "iface/geom/mesh.h"
#include "iface/scene/node.h"

namespace iface {

namespace {

// Newell's method: the polygon's normal scaled by twice its area (exact for planar polygons,
// robust for slightly non-planar ones).
Vec3 newell(const std::vector<Vec3>& pts, const std::vector<std::int32_t>& face) {
  Vec3 n;
  for (std::size_t i = 0; i < face.size(); ++i) {
    const Vec3& a = pts[static_cast<std::size_t>(face[i])];
    const Vec3& b = pts[static_cast<std::size_t>(face[(i + 1) % face.size()])];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

}  // namespace

std::vector<std::vector<std::int32_t>> splitFaces(const std::vector<std::int32_t>& coord_index) {
  std::vector<std::vector<std::int32_t>> faces;
  std::vector<std::int32_t> cur;
  for (std::int32_t i : coord_index) {
    if (i < 0) {
      if (cur.size() >= 3) faces.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(i);
    }
  }
  if (cur.size() >= 3) faces.push_back(cur);
  return faces;
}

std::vector<Vec3> creaseNormals(const std::vector<Vec3>& points, const std::vector<std::vector<std::int32_t>>& faces,
                                float crease_angle, bool ccw) {
  std::vector<Vec3> face_n(faces.size());  // area-weighted
  std::vector<Vec3> face_u(faces.size());  // unit
  for (std::size_t f = 0; f < faces.size(); ++f) {
    face_n[f] = newell(points, faces[f]) * (ccw ? 0.5f : -0.5f);
    face_u[f] = normalize(face_n[f]);
  }
  // Faces around each point.
  std::vector<std::vector<std::uint32_t>> around(points.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (std::int32_t v : faces[f]) {
      auto& list = around[static_cast<std::size_t>(v)];
      if (list.empty() || list.back() != f) list.push_back(static_cast<std::uint32_t>(f));
    }
  const float cos_crease = std::cos(crease_angle);
  std::vector<Vec3> out;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (std::int32_t v : faces[f]) {
      Vec3 sum;
      for (std::uint32_t g : around[static_cast<std::size_t>(v)]) {
        // Smooth across g when the angle between the faces is below the crease angle (or it is f).
        if (g == f || dot(face_u[f], face_u[g]) > cos_crease) sum += face_n[g];
      }
      Vec3 n = normalize(sum);
      if (length(n) == 0) n = face_u[f];
      if (length(n) == 0) {  // a degenerate face: any neighbour's normal, else +Z
        Vec3 all;
        for (std::uint32_t g : around[static_cast<std::size_t>(v)]) all += face_n[g];
        n = length(all) > 0 ? normalize(all) : Vec3{0, 0, 1};
      }
      out.push_back(n);
    }
  }
  return out;
}

std::vector<std::array<std::uint32_t, 3>> triangulatePolygon(const std::vector<Vec3>& c, bool convex) {
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::size_t n = c.size();
  if (n < 3) return tris;
  if (convex || n == 3) {
    for (std::uint32_t i = 1; i + 1 < n; ++i) tris.push_back({0, i, i + 1});
    return tris;
  }
  // Ear clipping in the plane of the polygon: project onto the two axes orthogonal to the
  // dominant component of its normal.
  Vec3 nrm;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& a = c[i];
    const Vec3& b = c[(i + 1) % n];
    nrm.x += (a.y - b.y) * (a.z + b.z);
    nrm.y += (a.z - b.z) * (a.x + b.x);
    nrm.z += (a.x - b.x) * (a.y + b.y);
  }
  int drop = std::fabs(nrm.x) > std::fabs(nrm.y) ? (std::fabs(nrm.x) > std::fabs(nrm.z) ? 0 : 2)
                                                  : (std::fabs(nrm.y) > std::fabs(nrm.z) ? 1 : 2);
  int u = (drop + 1) % 3, w = (drop + 2) % 3;
  float sign = nrm[drop] >= 0 ? 1.0f : -1.0f;
  std::vector<std::array<double, 2>> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = {c[i][u], c[i][w]};
  auto area2 = [&](std::size_t a, std::size_t b, std::size_t d) {
    return ((p[b][0] - p[a][0]) * (p[d][1] - p[a][1]) - (p[d][0] - p[a][0]) * (p[b][1] - p[a][1])) * sign;
  };
  std::vector<std::uint32_t> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
  std::size_t guard = 0;
  while (idx.size() > 3 && guard++ < n * n) {
    bool clipped = false;
    for (std::size_t i = 0; i < idx.size(); ++i) {
      std::size_t a = idx[(i + idx.size() - 1) % idx.size()], b = idx[i], d = idx[(i + 1) % idx.size()];
      if (area2(a, b, d) <= 0) continue;  // reflex (or degenerate) corner: not an ear
      bool inside = false;
      for (std::uint32_t k : idx) {
        if (k == a || k == b || k == d) continue;
        if (area2(a, b, k) >= 0 && area2(b, d, k) >= 0 && area2(d, a, k) >= 0) {
          inside = true;
          break;
        }
      }
      if (inside) continue;
      tris.push_back({static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(d)});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
      break;
    }
    if (!clipped) break;  // self-intersecting: fan the rest
  }
  for (std::size_t i = 1; i + 1 < idx.size(); ++i) tris.push_back({idx[0], idx[i], idx[i + 1]});
  return tris;
}

namespace {

std::vector<Vec3> vec3s(const FieldValue& v) {
  std::vector<Vec3> out;
  const auto& f = v.floats();
  out.reserve(f.size() / 3);
  for (std::size_t i = 0; i + 2 < f.size(); i += 3) out.push_back({f[i], f[i + 1], f[i + 2]});
  return out;
}

struct VertexKey {
  std::uint32_t coord;
  float n[3];
  std::int32_t color;  // index into the corner attribute table, or -1
  std::int32_t tc;
  bool operator==(const VertexKey& o) const {
    return coord == o.coord && std::memcmp(n, o.n, sizeof n) == 0 && color == o.color && tc == o.tc;
  }
};
struct VertexKeyHash {
  std::size_t operator()(const VertexKey& k) const {
    std::uint32_t b[3];
    std::memcpy(b, k.n, sizeof b);
    std::size_t h = k.coord * 0x9E3779B1u;
    for (std::uint32_t x : b) h = (h ^ x) * 0x100000001B3ull;
    return h ^ (static_cast<std::size_t>(k.color) * 31 + static_cast<std::size_t>(k.tc));
  }
};

}  // namespace

TriMesh buildIndexedFaceSet(const Node& ifs, DiagnosticSink& sink, const MeshOptions& opts) {
  TriMesh m;
  m.solid = ifs.value("solid").asBool();
  const bool ccw = ifs.value("ccw").asBool();
  const bool convex = ifs.value("convex").asBool();
  const float crease = ifs.value("creaseAngle").asFloat();
  const Node* coord = ifs.child("coord");
  if (!coord) return m;
  std::vector<Vec3> points = opts.points_override ? *opts.points_override : vec3s(coord->value("point"));
  const auto& ci = ifs.value("coordIndex").ints();

  // Faces, with the coordIndex position of each corner (per-vertex index arrays follow it).
  std::vector<std::vector<std::int32_t>> faces;
  std::vector<std::vector<std::size_t>> corner_pos;
  {
    std::vector<std::int32_t> cur;
    std::vector<std::size_t> pos;
    bool bad = false;
    auto flush = [&]() {
      if (!bad && cur.size() >= 3) {
        faces.push_back(cur);
        corner_pos.push_back(pos);
      }
      cur.clear();
      pos.clear();
      bad = false;
    };
    for (std::size_t i = 0; i < ci.size(); ++i) {
      if (ci[i] < 0) {
        flush();
        continue;
      }
      if (static_cast<std::size_t>(ci[i]) >= points.size()) {
        if (!bad)
          sink.warning(ifs.loc, "IndexedFaceSet: coordIndex " + std::to_string(ci[i]) + " (position " + std::to_string(i) +
                                    ") is past the " + std::to_string(points.size()) + " points; the face is dropped");
        bad = true;
      }
      cur.push_back(ci[i]);
      pos.push_back(i);
    }
    flush();
  }

  // Normals, one per corner.
  std::vector<Vec3> corner_normals;
  const Node* normal = ifs.child("normal");
  const bool npv = ifs.value("normalPerVertex").asBool();
  if (normal) {
    std::vector<Vec3> vectors = opts.normals_override ? *opts.normals_override : vec3s(normal->value("vector"));
    const auto& ni = ifs.value("normalIndex").ints();
    bool warned = false;
    auto pick = [&](std::int64_t k) -> Vec3 {
      if (k >= 0 && static_cast<std::size_t>(k) < vectors.size()) return normalize(vectors[static_cast<std::size_t>(k)]);
      if (!warned) sink.warning(ifs.loc, "IndexedFaceSet: normal index " + std::to_string(k) + " is out of range");
      warned = true;
      return {0, 0, 1};
    };
    for (std::size_t f = 0; f < faces.size(); ++f)
      for (std::size_t k = 0; k < faces[f].size(); ++k) {
        std::int64_t idx;
        if (npv) idx = ni.empty() ? faces[f][k] : (corner_pos[f][k] < ni.size() ? ni[corner_pos[f][k]] : -1);
        else idx = ni.empty() ? static_cast<std::int64_t>(f) : (f < ni.size() ? ni[f] : -1);
        corner_normals.push_back(pick(idx));
      }
  } else if (npv) {
    corner_normals = creaseNormals(points, faces, crease, ccw);
  } else {
    for (const auto& face : faces) {
      Vec3 n = normalize(newell(points, face) * (ccw ? 1.0f : -1.0f));
      for (std::size_t k = 0; k < face.size(); ++k) corner_normals.push_back(n);
    }
  }

  // Colors, as indices into the Color node's list (clause 6.23 colorPerVertex/colorIndex).
  std::vector<Vec3> palette;
  std::vector<std::int32_t> corner_color;
  if (const Node* color = ifs.child("color")) {
    palette = vec3s(color->value("color"));
    const auto& cix = ifs.value("colorIndex").ints();
    const bool cpv = ifs.value("colorPerVertex").asBool();
    for (std::size_t f = 0; f < faces.size(); ++f)
      for (std::size_t k = 0; k < faces[f].size(); ++k) {
        std::int64_t idx;
        if (cpv) idx = cix.empty() ? faces[f][k] : (corner_pos[f][k] < cix.size() ? cix[corner_pos[f][k]] : -1);
        else idx = cix.empty() ? static_cast<std::int64_t>(f) : (f < cix.size() ? cix[f] : -1);
        if (idx < 0 || static_cast<std::size_t>(idx) >= palette.size()) idx = -1;
        corner_color.push_back(static_cast<std::int32_t>(idx));
      }
  }

  // Texture coordinates: the TextureCoordinate node, or the default mapping over the bounding box.
  std::vector<std::array<float, 2>> tcs;
  std::vector<std::int32_t> corner_tc;
  if (const Node* tc = ifs.child("texCoord")) {
    const auto& f = tc->value("point").floats();
    for (std::size_t i = 0; i + 1 < f.size(); i += 2) tcs.push_back({f[i], f[i + 1]});
    const auto& ti = ifs.value("texCoordIndex").ints();
    for (std::size_t fc = 0; fc < faces.size(); ++fc)
      for (std::size_t k = 0; k < faces[fc].size(); ++k) {
        std::int64_t idx = ti.empty() ? faces[fc][k] : (corner_pos[fc][k] < ti.size() ? ti[corner_pos[fc][k]] : -1);
        if (idx < 0 || static_cast<std::size_t>(idx) >= tcs.size()) idx = -1;
        corner_tc.push_back(static_cast<std::int32_t>(idx));
      }
    m.explicit_texcoords = true;
  } else if (!points.empty()) {
    Vec3 lo = points[0], hi = points[0];
    for (const Vec3& p : points)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    Vec3 size = hi - lo;
    int order[3] = {0, 1, 2};
    std::stable_sort(order, order + 3, [&](int a, int b) { return size[a] > size[b]; });
    float s_size = size[order[0]] > 0 ? size[order[0]] : 1.0f;
    for (const Vec3& p : points) tcs.push_back({(p[order[0]] - lo[order[0]]) / s_size, (p[order[1]] - lo[order[1]]) / s_size});
    for (const auto& face : faces)
      for (std::int32_t v : face) corner_tc.push_back(v);
  }

  // Emit triangles, merging corners whose attributes all agree.
  std::unordered_map<VertexKey, std::uint32_t, VertexKeyHash> index_of;
  std::size_t corner = 0;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const auto& face = faces[f];
    std::vector<std::uint32_t> vid(face.size());
    for (std::size_t k = 0; k < face.size(); ++k, ++corner) {
      VertexKey key{};
      key.coord = static_cast<std::uint32_t>(face[k]);
      Vec3 n = corner_normals[corner];
      key.n[0] = n.x;
      key.n[1] = n.y;
      key.n[2] = n.z;
      key.color = corner_color.empty() ? -1 : corner_color[corner];
      key.tc = corner_tc.empty() ? -1 : corner_tc[corner];
      auto [it, fresh] = index_of.emplace(key, static_cast<std::uint32_t>(m.positions.size()));
      if (fresh) {
        m.positions.push_back(points[key.coord]);
        m.normals.push_back(n);
        m.source_coord.push_back(key.coord);
        if (!palette.empty()) m.colors.push_back(key.color >= 0 ? palette[static_cast<std::size_t>(key.color)] : Vec3{1, 1, 1});
        if (!tcs.empty()) m.texcoords.push_back(key.tc >= 0 ? tcs[static_cast<std::size_t>(key.tc)] : std::array<float, 2>{0, 0});
      }
      vid[k] = it->second;
      m.corner_vertex.push_back(it->second);
    }
    std::vector<Vec3> pts(face.size());
    for (std::size_t k = 0; k < face.size(); ++k) pts[k] = points[static_cast<std::size_t>(face[k])];
    for (const auto& t : triangulatePolygon(pts, convex)) {
      // Output triangles are counter-clockwise from the front: reverse clockwise (ccw FALSE) faces.
      if (ccw) {
        m.indices.insert(m.indices.end(), {vid[t[0]], vid[t[1]], vid[t[2]]});
      } else {
        m.indices.insert(m.indices.end(), {vid[t[0]], vid[t[2]], vid[t[1]]});
      }
    }
  }
  return m;
}

}  // namespace iface
