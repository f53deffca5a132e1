// Box, Sphere, Cylinder, Cone (clauses 6.4, 6.44, 6.17, 6.11) with their standard texture
// mappings, and ElevationGrid (6.18) and Extrusion (6.19) turned into IndexedFaceSets.
#include <algorithm>
#include <cmath>

#include "iface/geom/mesh.h"
#include "iface/scene/node.h"

namespace iface {

namespace {

constexpr double kPi = 3.14159265358979323846;

void addVertex(TriMesh& m, Vec3 p, Vec3 n, float s, float t) {
  m.positions.push_back(p);
  m.normals.push_back(n);
  m.texcoords.push_back({s, t});
  m.source_coord.push_back(~0u);
}

void addQuad(TriMesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
  m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
}

void box(const Node& n, TriMesh& m) {
  const auto& sz = n.value("size").floats();
  Vec3 h(sz[0] / 2, sz[1] / 2, sz[2] / 2);
  // Each face: normal, and the directions of s and t across it as seen from outside (clause 6.4:
  // the image upright on the four sides with +Y up; on top with -Z up; on the bottom with +Z up).
  struct Face {
    Vec3 n, s, t;
  };
  const Face faces[6] = {{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}},
                         {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                         {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}}, {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};
  for (const Face& f : faces) {
    auto base = static_cast<std::uint32_t>(m.positions.size());
    const float st[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (const auto& c : st) {
      Vec3 p = mul(f.n + f.s * (c[0] * 2 - 1) + f.t * (c[1] * 2 - 1), h);
      addVertex(m, p, f.n, c[0], c[1]);
    }
    addQuad(m, base, base + 1, base + 2, base + 3);
  }
}

// The point at longitude s (0 at -Z, counter-clockwise seen from +Y) on a circle of radius r.
Vec3 around(double s, double r, double y) {
  double phi = 2 * kPi * s;
  return {static_cast<float>(-r * std::sin(phi)), static_cast<float>(y), static_cast<float>(-r * std::cos(phi))};
}

void sphere(const Node& n, TriMesh& m, int segments) {
  double r = n.value("radius").asFloat();
  int rings = std::max(4, segments / 2);
  for (int j = 0; j <= rings; ++j) {
    double t = static_cast<double>(j) / rings;  // 0 at the bottom (-Y), 1 at the top
    double theta = kPi * (1 - t);
    double y = r * std::cos(theta), ring = r * std::sin(theta);
    for (int i = 0; i <= segments; ++i) {
      double s = static_cast<double>(i) / segments;
      Vec3 p = around(s, ring, y);
      addVertex(m, p, normalize(p), static_cast<float>(s), static_cast<float>(t));
    }
  }
  auto row = static_cast<std::uint32_t>(segments + 1);
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      std::uint32_t a = static_cast<std::uint32_t>(j) * row + static_cast<std::uint32_t>(i);
      addQuad(m, a, a + 1, a + row + 1, a + row);
    }
}

// A disc cap at height y facing `up` (+1 or -1): texture as seen from outside (clause 6.17).
void cap(TriMesh& m, double r, double y, float up, int segments) {
  auto center = static_cast<std::uint32_t>(m.positions.size());
  addVertex(m, {0, static_cast<float>(y), 0}, {0, up, 0}, 0.5f, 0.5f);
  for (int i = 0; i <= segments; ++i) {
    Vec3 p = around(static_cast<double>(i) / segments, r, y);
    // Top seen from above with -Z up: s = x, t = -z. Bottom seen from below with +Z up: t = z.
    float s = 0.5f + p.x / static_cast<float>(2 * r);
    float t = up > 0 ? 0.5f - p.z / static_cast<float>(2 * r) : 0.5f + p.z / static_cast<float>(2 * r);
    addVertex(m, p, {0, up, 0}, s, t);
  }
  for (int i = 0; i < segments; ++i) {
    std::uint32_t a = center + 1 + static_cast<std::uint32_t>(i);
    if (up > 0) m.indices.insert(m.indices.end(), {center, a, a + 1});
    else m.indices.insert(m.indices.end(), {center, a + 1, a});
  }
}

void cylinderOrCone(const Node& n, TriMesh& m, bool cone, int segments) {
  double h = n.value("height").asFloat();
  double r_bottom = cone ? n.value("bottomRadius").asFloat() : n.value("radius").asFloat();
  double r_top = cone ? 0.0 : r_bottom;
  bool side = n.value("side").asBool();
  bool bottom = n.value("bottom").asBool();
  bool top = !cone && n.value("top").asBool();
  if (side) {
    auto base = static_cast<std::uint32_t>(m.positions.size());
    double slope = (r_bottom - r_top) / h;  // outward normal tilts up by this much
    for (int j = 0; j <= 1; ++j)
      for (int i = 0; i <= segments; ++i) {
        double s = static_cast<double>(i) / segments;
        double r = j ? r_top : r_bottom;
        Vec3 p = around(s, r, j ? h / 2 : -h / 2);
        Vec3 dir = around(s, 1, 0);
        Vec3 nrm = normalize(Vec3(dir.x, static_cast<float>(slope), dir.z));
        addVertex(m, p, nrm, static_cast<float>(s), static_cast<float>(j));
      }
    auto row = static_cast<std::uint32_t>(segments + 1);
    for (int i = 0; i < segments; ++i) {
      std::uint32_t a = base + static_cast<std::uint32_t>(i);
      addQuad(m, a, a + 1, a + row + 1, a + row);
    }
  }
  if (bottom) cap(m, r_bottom, -h / 2, -1, segments);
  if (top) cap(m, r_top, h / 2, 1, segments);
}

std::vector<Vec3> vec3s(const std::vector<float>& f) {
  std::vector<Vec3> out;
  for (std::size_t i = 0; i + 2 < f.size(); i += 3) out.push_back({f[i], f[i + 1], f[i + 2]});
  return out;
}

// Builds an IndexedFaceSet equivalent of an ElevationGrid or Extrusion in a scratch scene and
// triangulates it with the IndexedFaceSet code, so both share every rule of clause 6.23.
struct ScratchIfs {
  Scene scene;
  Node* ifs = scene.newNode(builtinNodeType("IndexedFaceSet"));
  void setCoords(std::vector<float> pts) {
    Node* c = scene.newNode(builtinNodeType("Coordinate"));
    c->set("point", FieldValue::ofFloats(FieldType::MFVec3f, std::move(pts)));
    ifs->set("coord", FieldValue::ofNodes(FieldType::SFNode, {c}));
  }
  void setTexCoords(std::vector<float> st, std::vector<std::int32_t> index = {}) {
    Node* t = scene.newNode(builtinNodeType("TextureCoordinate"));
    t->set("point", FieldValue::ofFloats(FieldType::MFVec2f, std::move(st)));
    ifs->set("texCoord", FieldValue::ofNodes(FieldType::SFNode, {t}));
    if (!index.empty()) ifs->set("texCoordIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(index)));
  }
};

void copyField(const Node& from, Node& to, const char* name) {
  if (const FieldValue* v = from.get(name)) to.set(name, *v);
}

TriMesh elevationGrid(const Node& n, DiagnosticSink& sink, const MeshOptions& opts) {
  int xd = n.value("xDimension").asInt(), zd = n.value("zDimension").asInt();
  float xs = n.value("xSpacing").asFloat(), zs = n.value("zSpacing").asFloat();
  const auto& height = n.value("height").floats();
  if (xd < 2 || zd < 2) return {};
  if (height.size() < static_cast<std::size_t>(xd) * static_cast<std::size_t>(zd)) {
    sink.warning(n.loc, "ElevationGrid has " + std::to_string(height.size()) + " heights, fewer than xDimension * zDimension = " +
                            std::to_string(static_cast<std::int64_t>(xd) * zd));  // in 64 bits: no overflow
    return {};
  }
  ScratchIfs s;
  std::vector<float> pts, st;
  for (int j = 0; j < zd; ++j)
    for (int i = 0; i < xd; ++i) {
      pts.insert(pts.end(), {i * xs, height[static_cast<std::size_t>(j * xd + i)], j * zs});
      st.insert(st.end(), {static_cast<float>(i) / static_cast<float>(xd - 1), static_cast<float>(j) / static_cast<float>(zd - 1)});
    }
  std::vector<std::int32_t> ci;
  for (int j = 0; j + 1 < zd; ++j)
    for (int i = 0; i + 1 < xd; ++i) {
      // Counter-clockwise seen from above (+Y) (clause 6.18).
      std::int32_t a = j * xd + i;
      ci.insert(ci.end(), {a, a + xd, a + xd + 1, a + 1, -1});
    }
  s.setCoords(std::move(pts));
  s.ifs->set("coordIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(ci)));
  if (const Node* tc = n.child("texCoord")) {
    s.ifs->set("texCoord", FieldValue::ofNodes(FieldType::SFNode, {const_cast<Node*>(tc)}));
  } else {
    s.setTexCoords(std::move(st));
  }
  for (const char* f : {"color", "normal", "colorPerVertex", "normalPerVertex", "creaseAngle", "solid", "ccw"})
    copyField(n, *s.ifs, f);
  TriMesh m = buildIndexedFaceSet(*s.ifs, sink, opts);
  m.explicit_texcoords = n.child("texCoord") != nullptr;
  return m;
}

TriMesh extrusion(const Node& n, DiagnosticSink& sink, const MeshOptions& opts) {
  const auto& csf = n.value("crossSection").floats();
  std::vector<Vec3> spine = vec3s(n.value("spine").floats());
  const auto& scf = n.value("scale").floats();
  const auto& orf = n.value("orientation").floats();
  std::size_t ncs = csf.size() / 2, ns = spine.size();
  if (ncs < 2 || ns < 2) return {};
  bool cs_closed = csf[0] == csf[2 * (ncs - 1)] && csf[1] == csf[2 * (ncs - 1) + 1];
  bool sp_closed = spine.front() == spine.back();
  // Spine-aligned cross-section planes (clause 6.19): Y along the spine, Z from its curvature.
  std::vector<Vec3> X(ns), Y(ns), Z(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    Vec3 prev = i > 0 ? spine[i - 1] : (sp_closed ? spine[ns - 2] : spine[0]);
    Vec3 next = i + 1 < ns ? spine[i + 1] : (sp_closed ? spine[1] : spine[ns - 1]);
    if (i == 0 && !sp_closed) next = spine[1], prev = spine[0];
    if (i == ns - 1 && !sp_closed) next = spine[ns - 1], prev = spine[ns - 2];
    Y[i] = normalize(next - prev);
    Vec3 z = (i > 0 && i + 1 < ns) || sp_closed ? cross(next - spine[i], prev - spine[i]) : Vec3{};
    Z[i] = normalize(z);
  }
  // Collinear points take the neighbouring Z; an entirely straight spine rotates +Y onto it.
  int first_z = -1;
  for (std::size_t i = 0; i < ns; ++i)
    if (length(Z[i]) > 0) {
      first_z = static_cast<int>(i);
      break;
    }
  if (first_z < 0) {
    Vec3 y = length(Y[0]) > 0 ? Y[0] : Vec3{0, 1, 0};
    Vec3 axis = cross(Vec3{0, 1, 0}, y);
    double angle = std::acos(std::clamp(static_cast<double>(y.y), -1.0, 1.0));
    Quat q = length(axis) > 1e-9f ? Quat::fromAxisAngle(axis.x, axis.y, axis.z, angle)
                                  : (y.y < 0 ? Quat::fromAxisAngle(1, 0, 0, kPi) : Quat{});
    for (std::size_t i = 0; i < ns; ++i) Z[i] = q.rotate({0, 0, 1});
  } else {
    for (std::size_t i = 0; i < ns; ++i)
      if (length(Z[i]) == 0) Z[i] = i > 0 ? Z[i - 1] : Z[static_cast<std::size_t>(first_z)];
    for (std::size_t i = 1; i < ns; ++i)
      if (dot(Z[i], Z[i - 1]) < 0) Z[i] = -Z[i];
  }
  for (std::size_t i = 0; i < ns; ++i) {
    if (length(Y[i]) == 0) Y[i] = i > 0 ? Y[i - 1] : Vec3{0, 1, 0};
    X[i] = normalize(cross(Y[i], Z[i]));
  }
  ScratchIfs s;
  std::vector<float> pts, st;
  std::vector<double> cs_len(ncs, 0), sp_len(ns, 0);
  for (std::size_t i = 1; i < ncs; ++i)
    cs_len[i] = cs_len[i - 1] + std::hypot(csf[2 * i] - csf[2 * i - 2], csf[2 * i + 1] - csf[2 * i - 1]);
  for (std::size_t j = 1; j < ns; ++j) sp_len[j] = sp_len[j - 1] + length(spine[j] - spine[j - 1]);
  for (std::size_t j = 0; j < ns; ++j) {
    std::size_t sj = std::min(j, scf.size() / 2 - 1), oj = std::min(j, orf.size() / 4 - 1);
    Quat o = Quat::fromAxisAngle(orf[4 * oj], orf[4 * oj + 1], orf[4 * oj + 2], orf[4 * oj + 3]);
    for (std::size_t i = 0; i < ncs; ++i) {
      Vec3 local(csf[2 * i] * scf[2 * sj], 0, csf[2 * i + 1] * scf[2 * sj + 1]);
      Vec3 r = o.rotate(local);
      Vec3 p = spine[j] + X[j] * r.x + Y[j] * r.y + Z[j] * r.z;
      pts.insert(pts.end(), {p.x, p.y, p.z});
      st.insert(st.end(), {static_cast<float>(cs_len.back() > 0 ? cs_len[i] / cs_len.back() : 0),
                           static_cast<float>(sp_len.back() > 0 ? sp_len[j] / sp_len.back() : 0)});
    }
  }
  std::vector<std::int32_t> ci, ti;
  for (std::size_t j = 0; j + 1 < ns; ++j)
    for (std::size_t i = 0; i + 1 < ncs; ++i) {
      auto a = static_cast<std::int32_t>(j * ncs + i);
      auto w = static_cast<std::int32_t>(ncs);
      ci.insert(ci.end(), {a, a + 1, a + w + 1, a + w, -1});
      ti.insert(ti.end(), {a, a + 1, a + w + 1, a + w, -1});
    }
  // Caps: the cross-section's own points, mapped by its bounding box.
  std::size_t cap_n = cs_closed ? ncs - 1 : ncs;
  float lo_x = csf[0], hi_x = csf[0], lo_z = csf[1], hi_z = csf[1];
  for (std::size_t i = 0; i < ncs; ++i) {
    lo_x = std::min(lo_x, csf[2 * i]);
    hi_x = std::max(hi_x, csf[2 * i]);
    lo_z = std::min(lo_z, csf[2 * i + 1]);
    hi_z = std::max(hi_z, csf[2 * i + 1]);
  }
  float span = std::max(hi_x - lo_x, hi_z - lo_z);
  if (span <= 0) span = 1;
  auto cap_tc_base = static_cast<std::int32_t>(st.size() / 2);
  for (std::size_t i = 0; i < cap_n; ++i) st.insert(st.end(), {(csf[2 * i] - lo_x) / span, (csf[2 * i + 1] - lo_z) / span});
  bool begin_cap = n.value("beginCap").asBool() && !sp_closed;
  bool end_cap = n.value("endCap").asBool() && !sp_closed;
  if (begin_cap && cap_n >= 3) {  // faces -spine: the cross-section order reversed
    for (std::size_t k = cap_n; k-- > 0;) {
      ci.push_back(static_cast<std::int32_t>(k));
      ti.push_back(cap_tc_base + static_cast<std::int32_t>(k));
    }
    ci.push_back(-1);
    ti.push_back(-1);
  }
  if (end_cap && cap_n >= 3) {
    for (std::size_t k = 0; k < cap_n; ++k) {
      ci.push_back(static_cast<std::int32_t>((ns - 1) * ncs + k));
      ti.push_back(cap_tc_base + static_cast<std::int32_t>(k));
    }
    ci.push_back(-1);
    ti.push_back(-1);
  }
  s.setCoords(std::move(pts));
  s.ifs->set("coordIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(ci)));
  s.setTexCoords(std::move(st), std::move(ti));
  for (const char* f : {"creaseAngle", "solid", "ccw", "convex"}) copyField(n, *s.ifs, f);
  TriMesh m = buildIndexedFaceSet(*s.ifs, sink, opts);
  m.explicit_texcoords = false;
  return m;
}

}  // namespace

bool buildPrimitive(const Node& g, TriMesh& m, DiagnosticSink& sink, const MeshOptions& opts) {
  if (!g.type->builtin) return false;
  const std::string& t = g.type->name;
  int seg = std::max(3, opts.segments);
  m = TriMesh{};
  if (t == "Box") box(g, m);
  else if (t == "Sphere") sphere(g, m, seg);
  else if (t == "Cylinder") cylinderOrCone(g, m, false, seg);
  else if (t == "Cone") cylinderOrCone(g, m, true, seg);
  else if (t == "ElevationGrid") m = elevationGrid(g, sink, opts);
  else if (t == "Extrusion") m = extrusion(g, sink, opts);
  else return false;
  if (t == "Box" || t == "Sphere" || t == "Cylinder" || t == "Cone") m.solid = true;
  return true;
}

bool buildGeometry(const Node& g, TriMesh& m, DiagnosticSink& sink, const MeshOptions& opts) {
  if (g.type->builtin && g.type->name == "IndexedFaceSet") {
    m = buildIndexedFaceSet(g, sink, opts);
    return true;
  }
  return buildPrimitive(g, m, sink, opts);
}

}  // namespace iface
