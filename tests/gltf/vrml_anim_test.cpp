// VRML animation both ways. Out: `iface bake -o OUT.wrl` writes interpolators that our parser and
// Castle Game Engine's independent reader accept, and that play the timeline within the
// tolerance. In: `iface convert` turns TimeSensor -> interpolator -> ROUTE graphs of real files into
// glTF animations that three.js plays like a VRML browser would (checked against a VRML evaluation
// written here from the spec's rules). And the round trip bake -> .wrl -> convert -> .glb plays
// the same as bake -> .glb.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "iface/anim/timeline.h"
#include "iface/base/file_io.h"
#include "iface/geom/flatten.h"
#include "iface/geom/mesh.h"
#include "iface/rig/keys.h"
#include "iface/render/image.h"
#include "iface/rig/rig.h"
#include "iface/scene/expand.h"
#include "iface/scene/interpolate.h"
#include "parsers/anim/load.h"
#include "parsers/vrml97/parser.h"
#include "support/test_support.h"

namespace iface {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string tools() { return test::sourceDir() + "/tools/node"; }
std::string iface() { return test::ifaceBinary(); }

json inspect(const std::string& file, const std::string& extra) {
  auto r = test::run("node " + tools() + "/inspect.mjs '" + file + "' " + extra);
  EXPECT_EQ(r.status, 0) << r.err;
  return json::parse(r.out.empty() ? "{}" : r.out);
}

int validatorErrors(const std::string& file) {
  auto r = test::run("node " + tools() + "/validate.mjs '" + file + "'");
  json j = json::parse(r.out.empty() ? "{\"errors\":-1}" : r.out);
  if (j["errors"] != 0) ADD_FAILURE() << j.dump();
  return j["errors"];
}

// ---------------------------------------------------------------- a VRML evaluation, from the spec

// The scene at time t as a VRML97 browser shows it: every TimeSensor running from time 0 (the
// glTF clips start at 0 too), each interpolator it drives evaluated at its fraction (clause 6.50,
// 4.6.8), and the value routed to its target field. With `only_sensor`, just the TimeSensors of
// those DEF names ("A" or "A+B", as a clip of sensors running together is named) run (the others stay at their initial values, as in a browser before a click).
void animateTo(Scene& s, double t, const std::string& only_sensor = "") {
  std::map<const Node*, float> fraction;
  for (const Statement& st : s.root.statements) {
    if (st.kind != Statement::Kind::kRoute) continue;
    const Route& r = *st.route;
    if (!r.from || !r.to || r.from->type->name != "TimeSensor" || r.from_event != "fraction_changed") continue;
    if (!only_sensor.empty() && ("+" + only_sensor + "+").find("+" + r.from->def_name + "+") == std::string::npos) continue;
    double cycle = r.from->value("cycleInterval").asTime();
    fraction[r.to] = timeSensorFraction(t, 0, cycle, r.from->value("loop").asBool());
  }
  // A ScalarInterpolator's value_changed routed to another interpolator's set_fraction (the
  // event cascade of clause 4.10.3: a baked mesh's pace), followed to the end of the chain.
  for (bool more = true; more;) {
    more = false;
    for (const Statement& st : s.root.statements) {
      if (st.kind != Statement::Kind::kRoute) continue;
      const Route& r = *st.route;
      auto f = fraction.find(r.from);
      if (f == fraction.end() || !r.to || r.from->type->name != "ScalarInterpolator" || r.from_event != "value_changed" ||
          r.to_event != "set_fraction" || fraction.count(r.to))
        continue;
      fraction[r.to] = interpolateLinear(r.from->value("key").floats(), r.from->value("keyValue").floats(), 1, f->second)[0];
      more = true;
    }
  }
  for (const Statement& st : s.root.statements) {
    if (st.kind != Statement::Kind::kRoute) continue;
    const Route& r = *st.route;
    auto f = fraction.find(r.from);
    if (f == fraction.end() || r.from_event != "value_changed" || !r.to || r.to_event == "set_fraction") continue;
    const Node* in = r.from;
    const auto& key = in->value("key").floats();
    const auto& kv = in->value("keyValue").floats();
    std::string field = r.to_event.rfind("set_", 0) == 0 ? r.to_event.substr(4) : r.to_event;
    const std::string& it = in->type->name;
    FieldValue v;
    if (it == "OrientationInterpolator") {
      auto q = interpolateOrientation(key, kv, f->second);
      v = FieldValue::ofFloats(FieldType::SFRotation, {q[0], q[1], q[2], q[3]});
    } else if (it == "PositionInterpolator") {
      v = FieldValue::ofFloats(FieldType::SFVec3f, interpolateLinear(key, kv, 3, f->second));
    } else if (it == "ColorInterpolator") {
      v = FieldValue::ofFloats(FieldType::SFColor, interpolateLinear(key, kv, 3, f->second));
    } else if (it == "ScalarInterpolator") {
      v = FieldValue::ofFloats(FieldType::SFFloat, interpolateLinear(key, kv, 1, f->second));
    } else if (it == "CoordinateInterpolator" || it == "NormalInterpolator") {
      std::size_t n = key.empty() ? 0 : kv.size() / key.size();
      v = FieldValue::ofFloats(FieldType::MFVec3f, interpolateLinear(key, kv, n, f->second));
    } else {
      continue;
    }
    const_cast<Node*>(r.to)->set(field, v);
  }
}

// World positions of every triangle mesh's vertices, in the exporter's vertex order (the split is
// made on the unanimated points, as the exporter makes it; the points then follow the animation).
// `flat`: flat faces share their vertices (MeshOptions::omit_flat_normals), as a static scene's
// conversion writes them; a scene whose Coordinates are animated keeps the per-face split.
std::vector<std::vector<Vec3>> worldMeshes(const Scene& still, Scene& moving, bool flat) {
  std::vector<std::vector<Vec3>> out;
  auto a = flattenScene(still), b = flattenScene(moving);
  DiagnosticSink quiet;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    const Node* g = a[i].geometry;
    if (!g || !g->type->builtin || g->type->name == "IndexedLineSet" || g->type->name == "PointSet" ||
        g->type->name == "Text")
      continue;
    const Node* app = a[i].shape->child("appearance");
    MeshOptions mo;
    mo.default_texcoords = app && app->child("texture");
    mo.omit_flat_normals = flat;
    TriMesh m;
    if (!buildGeometry(*g, m, quiet, mo) || m.indices.empty()) continue;
    std::vector<Vec3> pts;
    if (const Node* c = b[i].geometry->type->find("coord") >= 0 ? b[i].geometry->child("coord") : nullptr) {
      const auto& f = c->value("point").floats();
      for (std::size_t k = 0; k + 2 < f.size(); k += 3) pts.push_back({f[k], f[k + 1], f[k + 2]});
    }
    std::vector<Vec3> w;
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      Vec3 p = m.source_coord[v] < pts.size() ? pts[m.source_coord[v]] : m.positions[v];
      w.push_back(b[i].world.transformPoint(p));
    }
    out.push_back(w);
  }
  return out;
}

// ---------------------------------------------------------------- the sample head, baked

class BakeWrl : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::tempDir("bake_wrl");
    std::string head = test::binaryDir() + "/samples/head";
    ASSERT_EQ(test::run(iface() + " extract --dir " + head + " -o " + dir_ + "/head.rig").status, 0);
    std::string src = test::sourceDir();
    for (const auto& e : fs::directory_iterator(src + "/samples/anim"))
      if (e.path().extension() == ".act") anim_ += " --actions " + e.path().string();
    anim_ += " --expressions " + src + "/samples/anim/expressions.set --script " + src +
             "/samples/anim/demo.script --fps 30 --duration 4";
  }
  // The weight timeline the bakes above play (the sample scene, 30 fps, 4 s), rendered here by the
  // animator library itself.
  bool timeline(const FaceRig& rig, anim::WeightTimeline& out) {
    anim::AnimationFiles files;
    for (const auto& e : fs::directory_iterator(test::sourceDir() + "/samples/anim"))
      if (e.path().extension() == ".act") files.action_files.push_back(e.path().string());
    files.expression_files = {test::sourceDir() + "/samples/anim/expressions.set"};
    files.script_file = test::sourceDir() + "/samples/anim/demo.script";
    DiagnosticSink sink;
    auto animation = anim::loadAnimation(rig.expressionNames(), files, sink);
    if (!animation) {
      ADD_FAILURE() << sink.formatAll();
      return false;
    }
    out = anim::renderTimeline(animation->library, *animation->script, 30, 4);
    return true;
  }
  std::string dir_, anim_;
};

TEST_F(BakeWrl, ParsesAndCastleReadsIt) {
  for (std::string mode : {"", "--loop", "--compact", "--compact --loop"}) {
    std::string out = dir_ + "/b.wrl";
    auto r = test::run(iface() + " bake " + dir_ + "/head.rig" + anim_ + " -o " + out + " " + mode);
    ASSERT_EQ(r.status, 0) << r.err;
    auto c = test::run(iface() + " check " + out);
    EXPECT_EQ(c.status, 0) << mode << c.err;
    EXPECT_EQ(c.err, "") << mode;
    if (test::run("command -v tovrmlx3d").status != 0) {
      if (test::runningInCi()) ADD_FAILURE() << "tovrmlx3d (Debian view3dscene) is missing: scripts/setup installs it";
      continue;
    }
    auto castle = test::run("tovrmlx3d " + out + " >/dev/null");
    EXPECT_EQ(castle.status, 0);
    EXPECT_EQ(castle.err, "") << mode << ": Castle Game Engine reports:\n" << castle.err;
  }
}

// -o X.wrl.gz writes the same file gzip-compressed (RFC 1952), which VRML97 browsers read.
TEST_F(BakeWrl, GzipOutputIsTheSameFileCompressed) {
  std::string plain = dir_ + "/g.wrl", gz = dir_ + "/g.wrl.gz";
  ASSERT_EQ(test::run(iface() + " bake " + dir_ + "/head.rig" + anim_ + " -o " + plain + " --loop").status, 0);
  ASSERT_EQ(test::run(iface() + " bake " + dir_ + "/head.rig" + anim_ + " -o " + gz + " --loop").status, 0);
  std::string a = test::readText(plain), b = test::readText(gz);
  ASSERT_GT(b.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(b[0]), 0x1f);
  EXPECT_EQ(static_cast<unsigned char>(b[1]), 0x8b);
  EXPECT_LT(b.size(), a.size() / 3);
  auto inflated = test::run("gzip -dc " + gz);
  EXPECT_TRUE(inflated.out == a) << "the inflated file differs from the plain bake";
  auto c = test::run(iface() + " check " + gz);
  EXPECT_EQ(c.status, 0) << c.err;
}

// ---------------------------------------------------------------- the plain bake's parts, read back

// Clause 6.23's crease normal of corner (face f, point v), computed here: the area-weighted
// normals (Newell vectors) of the faces around v whose angle to f's is below the crease angle.
// With `only`, just the faces it marks count (f itself too only when marked).
Vec3 creaseNormal(const std::vector<std::vector<std::int32_t>>& faces, const std::vector<std::vector<std::size_t>>& faces_at,
                  const std::vector<Vec3>& pts, std::size_t f, std::size_t v, float crease,
                  const std::vector<bool>* only = nullptr) {
  auto newell = [&](std::size_t g) {
    Vec3 n;
    const auto& fc = faces[g];
    for (std::size_t i = 0; i < fc.size(); ++i) {
      const Vec3& a = pts[static_cast<std::size_t>(fc[i])];
      const Vec3& b = pts[static_cast<std::size_t>(fc[(i + 1) % fc.size()])];
      n = n + Vec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    return n;
  };
  const Vec3 nf = normalize(newell(f));
  Vec3 sum;
  for (std::size_t g : faces_at[v]) {
    const Vec3 ng = newell(g);
    if (only && !(*only)[g]) continue;
    if (g == f || std::acos(std::clamp(static_cast<double>(dot(nf, normalize(ng))), -1.0, 1.0)) < crease) sum = sum + ng;
  }
  return normalize(sum);
}

// The plain bake of the sample scene, parsed, and each of its face sets' points tied to the rig
// point it stands for: the Coordinates of a rig mesh are the mesh's own (its key) and those named
// after it ("IFACE_<key>_part<N>"); a part point is the rig point at its initial (canonical)
// position, which the bake writes rounded to well under the tolerance.
struct PartPoint {
  std::string coord;  // the Coordinate's node key
  std::size_t index = 0;
  std::size_t rig_point = 0;
  // Rig points at that position (more than one where the mesh has coincident points: the one
  // whose motion it plays is chosen below).
  std::vector<std::size_t> candidates;
};

// Both ways of writing the moving meshes: the default, which splits the skin and keeps the lips,
// teeth and eyelids whole (smaller so), and `--parts split`, which splits all of them.
class BakeWrlParts : public BakeWrl, public ::testing::WithParamInterface<const char*> {};
INSTANTIATE_TEST_SUITE_P(Forms, BakeWrlParts, ::testing::Values("smaller", "split", "shared"));

TEST_P(BakeWrlParts, PartsPlayTheRigWithinToleranceWithoutCracks) {
  const std::string form = GetParam();
  std::string out = dir_ + "/p-" + form + ".wrl";
  auto r = test::run(iface() + " bake " + dir_ + "/head.rig" + anim_ + " -o " + out + " --loop --parts " + form);
  ASSERT_EQ(r.status, 0) << r.err;
  DiagnosticSink sink;
  auto rig = FaceRig::load(dir_ + "/head.rig", sink);
  auto baked = parseVrmlFile(out, ParseOptions{}, sink);
  ASSERT_TRUE(rig && baked) << sink.formatAll();
  double size = 0;
  for (const RigMesh& m : rig->meshes())
    if (!m.is_normal) size = std::max<double>(size, m.diagonal);
  const double tol = 1e-4 * size;  // the default --tolerance, in scene units (per coordinate)
  anim::WeightTimeline tl;
  ASSERT_TRUE(timeline(*rig, tl));
  ASSERT_EQ(tl.frames, 121u);
  const Scene& canonical = rig->canonicalScene();
  NodeKeys ckeys = computeNodeKeys(canonical);
  NodeKeys keys = computeNodeKeys(*baked);
  // A baked Coordinate's points in its rig mesh's own frame: the bake may put a mesh under a
  // Transform of its own (its grid: whole numbers of its rounding step, docs/vrml-bake.md), so a
  // baked point goes through the baked scene's matrix of its face set and back through the
  // canonical scene's matrix of the mesh, both at rest (clause 6.52).
  std::map<std::string, Mat4> canon_world, baked_world, to_mesh;
  for (const DrawItem& d : flattenScene(canonical))
    if (d.geometry && d.geometry->child("coord")) canon_world[ckeys.key_of.at(d.geometry->child("coord"))] = d.world;
  for (const DrawItem& d : flattenScene(*baked))
    if (d.geometry && d.geometry->child("coord")) baked_world[keys.key_of.at(d.geometry->child("coord"))] = d.world;
  std::size_t gridded = 0;
  std::set<std::string> routed;  // Coordinates that an interpolator drives
  for (const Statement& st : baked->root.statements)
    if (st.kind == Statement::Kind::kRoute && st.route->to_event == "set_point") routed.insert(st.route->to_node);

  // Per moving rig mesh: its part points, and its canonical faces (for the normals).
  std::map<std::size_t, std::vector<PartPoint>> parts;
  std::size_t split_meshes = 0, whole_meshes = 0;
  for (std::size_t m = 0; m < rig->meshes().size(); ++m) {
    const RigMesh& mesh = rig->meshes()[m];
    if (mesh.is_normal) continue;
    std::vector<std::string> coords;
    for (const auto& kv : keys.ordered)
      if (kv.second->type->name == "Coordinate" &&
          (kv.first == mesh.key || kv.second->def_name.rfind("IFACE_" + mesh.key + "_part", 0) == 0))
        coords.push_back(kv.first);
    ASSERT_FALSE(coords.empty()) << mesh.key;
    const bool driven = routed.count(keys.by_key.at(coords[0])->def_name.empty() ? coords[0] : keys.by_key.at(coords[0])->def_name) > 0;
    if (coords.size() == 1 && !driven) continue;  // a still mesh
    ++(coords.size() == 1 ? whole_meshes : split_meshes);
    std::vector<bool> covered(mesh.points.size(), false);
    std::size_t moving_points = 0, points = 0;
    for (const std::string& ck : coords) {
      Mat4 back;
      ASSERT_TRUE(canon_world.at(mesh.key).inverse(back));
      const Mat4& m2 = to_mesh[ck] = back * baked_world.at(ck);
      gridded += std::fabs(m2.m[0] - 1) > 1e-3;
      const auto& f = keys.by_key.at(ck)->value("point").floats();
      for (std::size_t i = 0; 3 * i + 2 < f.size(); ++i) {
        Vec3 p = m2.transformPoint(Vec3(f[3 * i], f[3 * i + 1], f[3 * i + 2]));
        PartPoint q{ck, i, 0, {}};
        for (std::size_t k = 0; k < mesh.points.size(); ++k)
          if (length(mesh.points[k] - p) <= 0.2 * tol) q.candidates.push_back(k);  // rounded by a tenth of tol per coordinate
        ASSERT_FALSE(q.candidates.empty()) << ck << " point " << i << ": no rig point at its position";
        q.rig_point = q.candidates[0];
        for (std::size_t k : q.candidates) covered[k] = true;
        parts[m].push_back(q);
        ++points;
        moving_points += routed.count(keys.by_key.at(ck)->def_name.empty() ? ck : keys.by_key.at(ck)->def_name);
      }
    }
    EXPECT_EQ(std::count(covered.begin(), covered.end(), true), static_cast<long>(mesh.points.size())) << mesh.key;
    if (mesh.key == "SkinCoord" && coords.size() > 1) {
      // The skin's points that never move carry no keys.
      EXPECT_LT(moving_points, points * 3 / 4) << moving_points << " of " << points;
    }
  }
  // The meshes are written on their grids (integers under a Transform): the points compared below
  // go through it.
  EXPECT_GT(gridded, 0u);
  if (form == "split" || form == "shared") {
    // The skin and the four eyelids in parts (the lips move all over: one part each, in bands of
    // keys a factor of four wide on their paces).
    EXPECT_GE(split_meshes, 5u);
  } else {
    // Over these four seconds the skin is smallest in the shared form, and the lips, the teeth
    // and the upper eyelids whole (docs/vrml-bake.md, Sizes); the parts' seams by keys are
    // checked with `--parts split`.
    EXPECT_GE(whole_meshes, 4u);
  }
  // Coincident points: the one whose pose the part point follows at three frames where they differ.
  {
    std::vector<std::unique_ptr<Scene>> at;
    std::vector<PosedRig> poses(3);
    const std::size_t frames[3] = {30, 60, 90};
    for (int i = 0; i < 3; ++i) {
      at.push_back(expandPrototypes(*baked, sink));
      animateTo(*at.back(), static_cast<double>(frames[i]) / 30.0);
      rig->pose(tl.frame(frames[i]), poses[static_cast<std::size_t>(i)]);
    }
    std::vector<NodeKeys> ks;
    for (auto& a : at) ks.push_back(computeNodeKeys(*a));
    std::size_t ambiguous = 0;
    for (auto& [m, pp] : parts)
      for (PartPoint& q : pp) {
        if (q.candidates.size() < 2) continue;
        ++ambiguous;
        double best = 1e30;
        for (std::size_t k : q.candidates) {
          double d = 0;
          for (std::size_t i = 0; i < 3; ++i) {
            const auto& f = ks[i].by_key.at(q.coord)->value("point").floats();
            d += length(to_mesh.at(q.coord).transformPoint(Vec3(f[3 * q.index], f[3 * q.index + 1], f[3 * q.index + 2])) -
                        poses[i].points[m][k]);
          }
          if (d < best) {
            best = d;
            q.rig_point = k;
          }
        }
      }
    EXPECT_LT(ambiguous, 200u);
  }

  // Sampled at every fifth frame and half-way between frames: each part point within the
  // tolerance of the rig's pose (at frames), and the copies of a seam point in world space equal
  // (within the two roundings of the written numbers, 2 x 0.5e-5 scene units) at every time.
  double worst = 0, worst_seam = 0, worst_normal = 0, worst_bend = 0;  // bend: radians
  std::size_t seams = 0, normals_checked = 0, shared_samples = 0, seam_normals = 0;
  for (std::size_t step = 0; step <= 240; step += 5) {
    const double t = static_cast<double>(step) / 60.0;
    const bool at_frame = step % 2 == 0;
    const std::size_t f = step / 2;
    auto copy = expandPrototypes(*baked, sink);
    animateTo(*copy, t);
    NodeKeys k2 = computeNodeKeys(*copy);
    std::map<std::string, Mat4> world;  // Coordinate key -> its face set's world matrix
    std::map<std::string, const Node*> face_set;
    for (const DrawItem& d : flattenScene(*copy))
      if (d.geometry && d.geometry->child("coord")) {
        world[k2.key_of.at(d.geometry->child("coord"))] = d.world;
        face_set[k2.key_of.at(d.geometry->child("coord"))] = d.geometry;
      }
    PosedRig posed;
    if (at_frame) rig->pose(tl.frame(f), posed);
    for (const auto& [m, pp] : parts) {
      std::map<std::size_t, std::vector<Vec3>> copies;
      std::vector<Vec3> played(rig->meshes()[m].points.size());
      for (const PartPoint& q : pp) {
        const auto& pts = k2.by_key.at(q.coord)->value("point").floats();
        ASSERT_LT(3 * q.index + 2, pts.size());
        const Vec3 local(pts[3 * q.index], pts[3 * q.index + 1], pts[3 * q.index + 2]);
        const Vec3 got = to_mesh.at(q.coord).transformPoint(local);
        played[q.rig_point] = got;
        copies[q.rig_point].push_back(world.at(q.coord).transformPoint(local));
        if (at_frame) {
          const Vec3 want = posed.points[m][q.rig_point];
          worst = std::max({worst, std::fabs(static_cast<double>(got.x - want.x)), std::fabs(static_cast<double>(got.y - want.y)),
                            std::fabs(static_cast<double>(got.z - want.z))});
        }
      }
      for (const auto& [v, c] : copies)
        if (c.size() > 1) {
          ++seams;
          for (const Vec3& x : c) worst_seam = std::max<double>(worst_seam, length(x - c[0]));
        }
      // Normals, at frames: each corner's written normal (normalized, as a browser uses it)
      // against the crease normal of the played points, computed here on the canonical faces.
      if (!at_frame || f % 20 != 0) continue;
      const Node* cifs = nullptr;
      for (const auto& kv : ckeys.ordered)
        if (kv.second->type->name == "IndexedFaceSet" && kv.second->child("coord") &&
            ckeys.key_of.at(kv.second->child("coord")) == rig->meshes()[m].key)
          cifs = kv.second;
      ASSERT_TRUE(cifs);
      std::vector<std::vector<std::int32_t>> faces = splitFaces(cifs->value("coordIndex").ints());
      std::vector<std::vector<std::size_t>> faces_at(played.size());
      std::map<std::vector<std::int32_t>, std::size_t> face_of;
      for (std::size_t g = 0; g < faces.size(); ++g) {
        for (std::int32_t v : faces[g]) faces_at[static_cast<std::size_t>(v)].push_back(g);
        face_of[faces[g]] = g;
      }
      const float crease = cifs->value("creaseAngle").asFloat();
      std::map<std::string, std::vector<std::size_t>> rig_of;  // part point -> rig point, per Coordinate
      for (const PartPoint& q : pp) {
        auto& v = rig_of[q.coord];
        if (v.size() <= q.index) v.resize(q.index + 1);
        v[q.index] = q.rig_point;
      }
      // The faces of a part without normals of its own: the browser makes its normals from
      // them alone (the whole mesh, or the moving part of the shared form).
      std::vector<bool> browsers(faces.size(), false);
      for (const auto& [ck, to_rig] : rig_of) {
        const Node* ifs = face_set.at(ck);
        if (ifs->child("normal")) continue;
        EXPECT_LE(rig_of.size(), 2u) << ck;
        if (rig_of.size() == 2) ++shared_samples;
        for (const auto& pf : splitFaces(ifs->value("coordIndex").ints())) {
          std::vector<std::int32_t> rf;
          for (std::int32_t i : pf) rf.push_back(static_cast<std::int32_t>(to_rig.at(static_cast<std::size_t>(i))));
          ASSERT_TRUE(face_of.count(rf)) << ck << ": a face that the canonical mesh does not have";
          browsers[face_of[rf]] = true;
        }
      }
      for (const auto& [ck, to_rig] : rig_of) {
        const Node* ifs = face_set.at(ck);
        const Node* normal = ifs->child("normal");
        if (!normal) continue;
        const auto& nv = normal->value("vector").floats();
        const auto& ni = ifs->value("normalIndex").ints();
        const auto part_faces = splitFaces(ifs->value("coordIndex").ints());
        std::size_t corner = 0;
        for (const auto& pf : part_faces) {
          std::vector<std::int32_t> rf;
          for (std::int32_t i : pf) rf.push_back(static_cast<std::int32_t>(to_rig.at(static_cast<std::size_t>(i))));
          ASSERT_TRUE(face_of.count(rf)) << ck << ": a face that the canonical mesh does not have";
          for (std::size_t c = 0; c < pf.size(); ++c, ++corner) {
            while (corner < ni.size() && ni[corner] < 0) ++corner;
            ASSERT_LT(corner, ni.size());
            const auto k = static_cast<std::size_t>(ni[corner]);
            const Vec3 got = normalize(Vec3(nv[3 * k], nv[3 * k + 1], nv[3 * k + 2]));
            // Where the corner's point is also a point of faces whose normals the browser makes,
            // the written normal is theirs (so that the shading does not step there): the
            // crease normal of those faces alone, which bends from the point's own normal by at
            // most 5 degrees.
            const auto rv = static_cast<std::size_t>(rf[c]);
            const bool seam = std::any_of(faces_at[rv].begin(), faces_at[rv].end(), [&](std::size_t g) { return browsers[g]; });
            const Vec3 own = creaseNormal(faces, faces_at, played, face_of[rf], rv, crease);
            const Vec3 want = seam ? creaseNormal(faces, faces_at, played, face_of[rf], rv, crease, &browsers) : own;
            if (seam) {
              worst_bend = std::max(worst_bend, std::acos(std::clamp(static_cast<double>(dot(want, own)), -1.0, 1.0)));
              ++seam_normals;
            }
            worst_normal = std::max({worst_normal, std::fabs(static_cast<double>(got.x - want.x)),
                                     std::fabs(static_cast<double>(got.y - want.y)), std::fabs(static_cast<double>(got.z - want.z))});
            ++normals_checked;
          }
        }
      }
    }
  }
  // Within the tolerance (per coordinate), with float slack.
  EXPECT_LE(worst, tol + 1e-6) << "tolerance " << tol;
  if (form == "split") {
    EXPECT_GT(seams, 1000u);
  }
  EXPECT_LE(worst_seam, 1.2e-5);
  // The normal tolerance (0.01 per component) and its rounding (0.0005), and the difference
  // between the arc a NormalInterpolator follows and the straight line evaluated here.
  if (form == "split") {
    EXPECT_GT(normals_checked, 10000u);
  }
  EXPECT_LE(worst_normal, 0.015);
  if (form != "split") {
    // The skin (at least) as a still part and a moving part with the browser's normals.
    EXPECT_GT(shared_samples, 0u);
    EXPECT_GT(seam_normals, 100u);
  }
  EXPECT_LE(worst_bend, 0.0873 + 1e-4);  // 5 degrees, in radians
  std::printf("worst point error %.3g (tolerance %.3g), worst seam gap %.3g over %zu seam samples, worst normal %.3g, "
              "seam normals bent by %.2f degrees at most over %zu\n",
              worst, tol, worst_seam, seams, worst_normal, worst_bend * 57.29578, seam_normals);
}

// Rigid motion: the baked rotations, evaluated with the spec's rules, within the rotation tolerance.
TEST_F(BakeWrl, RotationsPlayTheTimelineWithinTolerance) {
  std::string out = dir_ + "/r.wrl";
  auto r = test::run(iface() + " bake " + dir_ + "/head.rig" + anim_ + " -o " + out + " --loop");
  ASSERT_EQ(r.status, 0) << r.err;
  DiagnosticSink sink;
  auto rig = FaceRig::load(dir_ + "/head.rig", sink);
  auto baked = parseVrmlFile(out, ParseOptions{}, sink);
  ASSERT_TRUE(rig && baked) << sink.formatAll();
  anim::WeightTimeline tl;
  ASSERT_TRUE(timeline(*rig, tl));
  PosedRig posed;
  std::size_t checked = 0;
  for (std::size_t f = 0; f < tl.frames; f += 7) {
    rig->pose(tl.frame(f), posed);
    auto copy = expandPrototypes(*baked, sink);
    animateTo(*copy, static_cast<double>(f) / 30.0);
    NodeKeys k2 = computeNodeKeys(*copy);
    for (std::size_t t = 0; t < rig->transforms().size(); ++t) {
      const auto& rv = k2.by_key.at(rig->transforms()[t].key)->value("rotation").floats();
      Quat got = Quat::fromAxisAngle(rv[0], rv[1], rv[2], rv[3]);
      Quat d = got * posed.transforms[t].rotation.conjugate();
      EXPECT_LE(2 * std::acos(std::min(1.0, std::fabs(d.normalized().w))), 0.0005 + 1e-5) << "frame " << f;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50u);
}

// A copy of a --loop bake whose clock runs from time 0 (startTime 0 and loop, what Castle's
// --screenshot plays from): the ProximitySensor's start route and the past stopTime removed, the
// interpolators untouched. False when the bake does not have them.
bool writeClockFromZero(const std::string& baked, const std::string& copy) {
  std::string text = test::readText(baked);
  const std::string start_route = "ROUTE IFACE_Start.enterTime TO IFACE_Clock.set_startTime\n";
  const std::string stop = "  stopTime 1\n";
  if (text.find(start_route) == std::string::npos || text.find(stop) == std::string::npos) return false;
  text.erase(text.find(start_route), start_route.size());
  text.erase(text.find(stop), stop.size());
  test::writeText(copy, text);
  return true;
}

// Castle Game Engine plays both forms: view3dscene (Debian), under Xvfb, draws the baked face
// at two times of the clip and the rig's own pose at those times (`iface pose`, one unsplit face
// set with the normals Castle computes); each baked picture matches the pose of its time and not
// the other. The plain form by its interpolators; the compact one by its Script's CastleScript
// url (Castle runs no ECMAScript). Castle's --screenshot loads the world at the screenshot's time,
// so the load start of --loop (a ProximitySensor's enterTime to the clock's startTime) would put
// every screenshot at the start of the clip: the pictures are taken of a copy whose clock runs
// from time 0 (startTime 0 and loop, what Castle starts at 0), the interpolators untouched.
TEST_F(BakeWrl, CastlePlaysTheFaceMoving) {
  if (test::run("command -v view3dscene && command -v xvfb-run").status != 0) {
    if (test::runningInCi()) FAIL() << "view3dscene or xvfb-run is missing: scripts/setup installs them";
    GTEST_SKIP() << "view3dscene or xvfb-run is missing";
  }
  DiagnosticSink sink;
  auto rig = FaceRig::load(dir_ + "/head.rig", sink);
  ASSERT_TRUE(rig) << sink.formatAll();
  anim::WeightTimeline tl;
  ASSERT_TRUE(timeline(*rig, tl));
  auto shot = [&](const std::string& file, double t, const std::string& png) {
    auto r = test::run("xvfb-run -a -s '-screen 0 640x480x24' view3dscene " + file + " --screenshot " + std::to_string(t) +
                       " " + png);
    EXPECT_EQ(r.status, 0) << r.err;
    auto img = loadImageFile(png);
    EXPECT_TRUE(img) << png;
    return img ? img->image : Image();
  };
  // Pixels whose colour differs by more than 16 of 255 in some channel.
  auto differ = [](const Image& a, const Image& b) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    std::size_t n = 0;
    for (std::size_t i = 0; i + 3 < a.rgba.size() && i + 3 < b.rgba.size(); i += 4) {
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])));
      n += d > 16;
    }
    return n;
  };
  const std::size_t frames[] = {0, 30, 75};
  std::vector<Image> posed;
  for (std::size_t f : frames) {
    std::string w;
    for (float x : tl.frame(f)) w += std::to_string(x) + " ";
    ASSERT_EQ(test::run(iface() + " pose " + dir_ + "/head.rig --weights '" + w + "' -o " + dir_ + "/posed.wrl").status, 0);
    posed.push_back(shot(dir_ + "/posed.wrl", 0, dir_ + "/posed" + std::to_string(f) + ".png"));
  }
  for (const Image& i : posed) ASSERT_FALSE(i.empty());
  // The default (over these 4 s every moving mesh whole, on its pace), the split (parts with
  // their own normals, on the meshes' paces) and the compact form.
  for (std::string mode : {"", "--parts split", "--compact"}) {
    SCOPED_TRACE("bake " + mode);
    std::string out = dir_ + "/castle.wrl";
    ASSERT_EQ(test::run(iface() + " bake " + dir_ + "/head.rig" + anim_ + " -o " + out + " --loop --quiet " + mode).status, 0);
    ASSERT_TRUE(writeClockFromZero(out, dir_ + "/castle0.wrl"));
    std::vector<Image> baked;
    for (std::size_t f : frames)
      baked.push_back(shot(dir_ + "/castle0.wrl", static_cast<double>(f) / 30.0, dir_ + "/baked" + std::to_string(f) + ".png"));
    for (const Image& i : baked) ASSERT_FALSE(i.empty());
    // At the clip's start every weight is 0. The plain form's face (explicit normals, clause
    // 6.23's crease normals as this project computes them) against the canonical face with the
    // normals Castle computes: what differs is the two normal computations' shading, nothing else.
    // The compact form has no normals of its own: Castle computes them as for the pose.
    const std::size_t still = differ(baked[0], posed[0]);
    const std::size_t moved = differ(baked[1], baked[2]);
    const std::size_t off1 = differ(baked[1], posed[1]), off2 = differ(baked[2], posed[2]);
    const std::size_t cross1 = differ(baked[1], posed[2]), cross2 = differ(baked[2], posed[1]);
    std::printf("Castle, bake %s: still face %zu pixels off; %zu pixels change between 1 s and 2.5 s; baked vs posed %zu"
                " and %zu; against the other time %zu and %zu\n",
                mode.c_str(), still, moved, off1, off2, cross1, cross2);
    // The face moves in Castle (the head turns, the jaw and the eyes move: thousands of pixels).
    EXPECT_GT(moved, 2000u);
    // And it moves like the rig: each picture is about as far from the pose at its time as the
    // still face is from the canonical one (the shading of the two normal computations, plus edge
    // pixels where the points differ by up to the tolerance), and far from the pose at the other
    // time.
    EXPECT_LT(off1, still * 3 / 2 + 200);
    EXPECT_LT(off2, still * 3 / 2 + 200);
    EXPECT_LT(off1 * 4, cross1);
    EXPECT_LT(off2 * 4, cross2);
  }
}

// The compact form's Script, run by a second ECMAScript engine (Node.js, with the few VRML
// field classes it uses), on the weights its CoordinateInterpolator gives at a frame (clause
// 6.14's linear interpolation, evaluated here): the points it sends equal the rig's pose within the
// weight tolerance times the offsets.
TEST_F(BakeWrl, CompactScriptComputesThePose) {
  std::string out = dir_ + "/c.wrl";
  ASSERT_EQ(test::run(iface() + " bake " + dir_ + "/head.rig" + anim_ + " -o " + out + " --compact --loop").status, 0);
  DiagnosticSink sink;
  auto rig = FaceRig::load(dir_ + "/head.rig", sink);
  auto baked = parseVrmlFile(out, ParseOptions{}, sink);
  ASSERT_TRUE(rig && baked) << sink.formatAll();
  anim::WeightTimeline tl;
  ASSERT_TRUE(timeline(*rig, tl));
  // The Script's source, from the PROTO body.
  std::string js;
  for (const Statement& st : baked->root.statements)
    if (st.kind == Statement::Kind::kProto && st.proto->name == "InterFaceBlend")
      for (const Statement& b : st.proto->body.statements)
        if (b.kind == Statement::Kind::kNode) js = b.node->value("url").strings().at(0);
  ASSERT_EQ(js.rfind("javascript:", 0), 0u);
  js = js.substr(11);
  NodeKeys keys = computeNodeKeys(*baked);
  int blends = 0;
  for (std::size_t f : {20u, 61u, 110u}) {
    const float fraction = timeSensorFraction(static_cast<double>(f) / 30.0, 0, 4, true);
    PosedRig posed;
    rig->pose(tl.frame(f), posed);
    for (const Statement& st : baked->root.statements) {
      if (st.kind != Statement::Kind::kNode || st.node->type->name != "InterFaceBlend") continue;
      const Node* blend = st.node;
      // Its weights (three to a vector), and the Coordinate it drives.
      json w = json::array();
      std::string coord_key;
      for (const Statement& r : baked->root.statements) {
        if (r.kind != Statement::Kind::kRoute) continue;
        if (r.route->to == blend) {
          const Node* ci = r.route->from;
          ASSERT_EQ(r.route->to_event, "set_weights");
          ASSERT_EQ(ci->type->name, "CoordinateInterpolator");
          const auto& key = ci->value("key").floats();
          const auto& kv = ci->value("keyValue").floats();
          ASSERT_FALSE(key.empty());
          const std::vector<float> v = interpolateLinear(key, kv, kv.size() / key.size(), fraction);
          for (std::size_t i = 0; i + 2 < v.size(); i += 3) w.push_back({v[i], v[i + 1], v[i + 2]});
        }
        if (r.route->from == blend) coord_key = keys.key_of.at(r.route->to);
      }
      ASSERT_FALSE(w.empty()) << coord_key;
      std::size_t m = 0;
      while (m < rig->meshes().size() && rig->meshes()[m].key != coord_key) ++m;
      ASSERT_LT(m, rig->meshes().size()) << coord_key;
      auto vec3s = [&](const char* field) {
        json a = json::array();
        const auto& v = blend->value(field).floats();
        for (std::size_t i = 0; i + 2 < v.size(); i += 3) a.push_back({v[i], v[i + 1], v[i + 2]});
        return a;
      };
      json data = {{"base", vec3s("base")}, {"offsets", vec3s("offsets")}, {"counts", blend->value("counts").ints()},
                   {"indices", blend->value("indices").ints()}, {"w", w}};
      std::string harness =
          "class SFVec3f { constructor(x, y, z) { this.x = x; this.y = y; this.z = z; }\n"
          "  add(o) { return new SFVec3f(this.x + o.x, this.y + o.y, this.z + o.z); }\n"
          "  multiply(s) { return new SFVec3f(this.x * s, this.y * s, this.z * s); } }\n"
          "class MFVec3f extends Array {}\n"
          "const data = JSON.parse(require('fs').readFileSync(process.argv[2], 'utf8'));\n"
          "const v3 = (a) => a.map((p) => new SFVec3f(p[0], p[1], p[2]));\n"
          "var base = v3(data.base), offsets = v3(data.offsets), counts = data.counts, indices = data.indices;\n"
          "var points_changed;\n" +
          js +
          "\nset_weights(v3(data.w));\n"
          "console.log(JSON.stringify(points_changed.map((p) => [p.x, p.y, p.z])));\n";
      test::writeText(dir_ + "/blend.js", harness);
      test::writeText(dir_ + "/blend.json", data.dump());
      auto r = test::run("node " + dir_ + "/blend.js " + dir_ + "/blend.json");
      ASSERT_EQ(r.status, 0) << r.err;
      json pts = json::parse(r.out);
      ASSERT_EQ(pts.size(), posed.points[m].size());
      // The weights are within 0.001 of the timeline's, so each point within 0.001 times the
      // sum of the offset lengths of the expressions (17 of at most about 0.3 scene units).
      double worst = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        Vec3 got(pts[i][0].get<float>(), pts[i][1].get<float>(), pts[i][2].get<float>());
        worst = std::max<double>(worst, length(got - posed.points[m][i]));
      }
      EXPECT_LE(worst, 0.001 * 17 * 0.3) << coord_key << " frame " << f;
      ++blends;
    }
  }
  EXPECT_GT(blends, 3);
}

// IEC 61966-2-1 section 5.2, written out here (not the library's): sRGB value to linear light and
// back (clamped to 0..1 first).
double srgbToLinearRef(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
double linearToSrgbRef(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
}

// Colour deltas in the VRML97 bake (docs/vrml-bake.md): a quad whose Color node's 4 colours and
// whose other shape's Material diffuseColor turn from 0.5 0.5 0.5 to 0.8 0.4 0.4 (sRGB), played by
// a ramp to weight 1 at 2 s and on to -0.5 at 4 s. Both forms: the Material through a
// ColorInterpolator, evaluated here with the spec's rules; the Color node through the
// InterFaceColors Script, run in Node.js with the field classes it uses. At sampled times both
// give encode(linear(0.5) + w (linear(c) - linear(0.5))) within 1/512 (the colour tolerance) and
// the weight tolerance, with w from `iface weights`. Castle reads the files with nothing to say.
TEST(BakeWrlColours, MaterialAndVertexColoursPlayTheHandComputedColours) {
  std::string dir = test::tempDir("bake_wrl_colours");
  auto face = [](const char* c) {
    return std::string("#VRML V2.0 utf8\n"
                       "Shape { appearance Appearance { material DEF M Material { diffuseColor ") + c + " } }\n"
                       "  geometry IndexedFaceSet { coord DEF P Coordinate { point [ 2 0 0, 3 0 0, 3 1 0 ] } coordIndex [ 0 1 2 -1 ] } }\n"
                       "Shape { geometry IndexedFaceSet { coord DEF Q Coordinate { point [ -1 -1 0, 1 -1 0, 1 1 0, -1 1 0 ] }\n"
                       "  color DEF QC Color { color [ " + c + ", " + c + ", " + c + ", " + c + " ] }\n"
                       "  coordIndex [ 0 1 2 3 -1 ] } }\n";
  };
  test::writeText(dir + "/canonical.wrl", face("0.5 0.5 0.5"));
  test::writeText(dir + "/redden.wrl", face("0.8 0.4 0.4"));
  test::writeText(dir + "/order.txt", "redden\n");
  ASSERT_EQ(test::run(iface() + " extract --dir " + dir + " -o " + dir + "/c.rig").status, 0);
  test::writeText(dir + "/r.act", "Action R 0 inf 0\n  redden 0 0 inf 0 linear 0 0 2 1 4 -0.5\n");
  test::writeText(dir + "/s.script", "group g alpha 0\nat 0 start R in g\n");
  const std::string anim = " --actions " + dir + "/r.act --script " + dir + "/s.script --fps 10 --duration 4";
  auto w = test::run(iface() + " weights " + dir + "/c.rig" + anim + " --json");
  ASSERT_EQ(w.status, 0) << w.err;
  const json frames = json::parse(w.out)["frames"];
  const double base = srgbToLinearRef(0.5), dr = srgbToLinearRef(0.8) - base, dg = srgbToLinearRef(0.4) - base;
  for (std::string mode : {"", "--compact"}) {
    SCOPED_TRACE("bake " + mode);
    const std::string out = dir + "/c" + (mode.empty() ? "" : "-compact") + ".wrl";
    auto bake = test::run(iface() + " bake " + dir + "/c.rig" + anim + " -o " + out + " --loop " + mode);
    ASSERT_EQ(bake.status, 0) << bake.err;
    EXPECT_EQ(bake.err.find("warning"), std::string::npos) << bake.err;
    auto check = test::run(iface() + " check " + out);
    EXPECT_EQ(check.status, 0) << check.err;
    EXPECT_EQ(check.err, "");
    if (test::run("command -v tovrmlx3d").status == 0) {
      auto castle = test::run("tovrmlx3d " + out + " >/dev/null");
      EXPECT_EQ(castle.status, 0);
      EXPECT_EQ(castle.err, "") << "Castle Game Engine reports:\n" << castle.err;
    } else if (test::runningInCi()) {
      ADD_FAILURE() << "tovrmlx3d (Debian view3dscene) is missing: scripts/setup installs it";
    }
    DiagnosticSink sink;
    auto baked = parseVrmlFile(out, ParseOptions{}, sink);
    ASSERT_TRUE(baked) << sink.formatAll();
    std::string js;
    for (const Statement& st : baked->root.statements)
      if (st.kind == Statement::Kind::kProto && st.proto->name == "InterFaceColors")
        for (const Statement& b : st.proto->body.statements)
          if (b.kind == Statement::Kind::kNode) js = b.node->value("url").strings().at(0);
    ASSERT_EQ(js.rfind("javascript:", 0), 0u);
    js = js.substr(11);
    const Node* colours = nullptr;
    for (const Statement& st : baked->root.statements)
      if (st.kind == Statement::Kind::kNode && st.node->type->name == "InterFaceColors") colours = st.node;
    ASSERT_NE(colours, nullptr);
    auto rgb = [](const std::vector<float>& v) {
      json a = json::array();
      for (std::size_t i = 0; i + 2 < v.size(); i += 3) a.push_back({v[i], v[i + 1], v[i + 2]});
      return a;
    };
    const std::vector<double> times = {0, 0.75, 2, 2.95, 3.6};  // Unit: seconds.
    json fractions = json::array();
    for (double t : times) fractions.push_back(timeSensorFraction(t, 0, 4, true));
    json data = {{"key", colours->value("key").floats()}, {"keyValue", rgb(colours->value("keyValue").floats())},
                 {"base", rgb(colours->value("base").floats())}, {"indices", colours->value("indices").ints()},
                 {"fractions", fractions}};
    std::string harness =
        "class SFColor { constructor(r, g, b) { this.r = r; this.g = g; this.b = b; } }\n"
        "class MFColor extends Array {}\n"
        "const data = JSON.parse(require('fs').readFileSync(process.argv[2], 'utf8'));\n"
        "const c3 = (a) => a.map((p) => new SFColor(p[0], p[1], p[2]));\n"
        "var key = data.key, keyValue = c3(data.keyValue), base = c3(data.base), indices = data.indices;\n"
        "var color_changed;\n" + js +
        "\nconst out = [];\n"
        "for (const f of data.fractions) { set_fraction(f); out.push(color_changed.map((c) => [c.r, c.g, c.b])); }\n"
        "console.log(JSON.stringify(out));\n";
    test::writeText(dir + "/colours.js", harness);
    test::writeText(dir + "/colours.json", data.dump());
    auto r = test::run("node " + dir + "/colours.js " + dir + "/colours.json");
    ASSERT_EQ(r.status, 0) << r.err;
    const json got = json::parse(r.out);
    ASSERT_EQ(got.size(), times.size());
    for (std::size_t i = 0; i < times.size(); ++i) {
      double x = times[i] * 10;
      std::size_t f0 = static_cast<std::size_t>(std::floor(x + 1e-9)), f1 = std::min(f0 + 1, frames.size() - 1);
      double u = x - static_cast<double>(f0);
      double a = frames[f0]["weights"][0], b = frames[f1]["weights"][0];
      const double wt = a + (b - a) * u;
      // Within the colour tolerance (1/512) plus what the weight tolerance (0.001) moves a colour
      // (at most 0.001 x 0.39 in linear light, under 0.002 encoded), plus rounding.
      const double tol = 1.0 / 512 + 0.002 + 1e-5;
      const double er = linearToSrgbRef(base + wt * dr), eg = linearToSrgbRef(base + wt * dg);
      ASSERT_EQ(got[i].size(), 4u);
      for (std::size_t v = 0; v < 4; ++v) {
        EXPECT_NEAR(got[i][v][0].get<double>(), er, tol) << "t=" << times[i] << " vertex " << v;
        EXPECT_NEAR(got[i][v][1].get<double>(), eg, tol) << "t=" << times[i] << " vertex " << v;
        EXPECT_NEAR(got[i][v][2].get<double>(), eg, tol) << "t=" << times[i] << " vertex " << v;
      }
      // The Material's ColorInterpolator, evaluated by the spec's rules (clause 4.6.8).
      Scene& s = *baked;
      animateTo(s, times[i]);
      const auto& d = computeNodeKeys(s).by_key.at("M")->value("diffuseColor").floats();
      EXPECT_NEAR(d[0], er, tol) << "t=" << times[i];
      EXPECT_NEAR(d[1], eg, tol) << "t=" << times[i];
    }
    // The ramp's ends by hand: 0.8 0.4 0.4 at 2 s (weight 1).
    EXPECT_NEAR(got[2][0][0].get<double>(), 0.8, 0.003);
    EXPECT_NEAR(got[2][0][1].get<double>(), 0.4, 0.003);

    // Castle Game Engine runs no ECMAScript: it takes the Script's CastleScript url. Under Xvfb,
    // view3dscene draws the unlit quad Q (no Appearance: its colours as they are, clause 6.5) at
    // the same times, on a copy whose clock runs from time 0 (what Castle's --screenshot plays,
    // as in CastlePlaysTheFaceMoving); the pixel at the picture's centre, on Q, must be the
    // hand-computed colour, within the tolerance above plus the 8-bit rounding.
    if (test::run("command -v view3dscene && command -v xvfb-run").status != 0) {
      if (test::runningInCi()) ADD_FAILURE() << "view3dscene or xvfb-run is missing: scripts/setup installs them";
      continue;
    }
    const std::string from0 = dir + "/castle" + (mode.empty() ? "" : "-compact") + ".wrl";
    ASSERT_TRUE(writeClockFromZero(out, from0));
    for (std::size_t i = 0; i < times.size(); ++i) {
      const std::string png = dir + "/castle" + std::to_string(i) + ".png";
      auto shot = test::run("xvfb-run -a -s '-screen 0 640x480x24' view3dscene " + from0 + " --screenshot " +
                            std::to_string(times[i]) + " " + png);
      ASSERT_EQ(shot.status, 0) << shot.err;
      auto img = loadImageFile(png);
      ASSERT_TRUE(img) << png;
      // Castle frames the whole scene: Q is the first shape along the middle row from the left,
      // read at the middle of its run of pixels that differ from the background (the corner's).
      const Image& im = img->image;
      ASSERT_GT(im.width, 0);
      const auto width = static_cast<std::size_t>(im.width);
      auto px = [&](std::size_t x, std::size_t y) { return 4 * (y * width + x); };
      auto background = [&](std::size_t p) {
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(im.rgba[p + c]) - int(im.rgba[c])));
        return d <= 8;
      };
      const auto row = static_cast<std::size_t>(im.height / 2);
      std::size_t x0 = 0;
      while (x0 < width && background(px(x0, row))) ++x0;
      std::size_t x1 = x0;
      while (x1 < width && !background(px(x1, row))) ++x1;
      ASSERT_GT(x1, x0 + 10) << "no quad on the middle row of " << png;
      const std::size_t at = px((x0 + x1) / 2, row);
      const double tol = (1.0 / 512 + 0.002 + 1e-5) * 255 + 1;  // Unit: 8-bit levels.
      const double want_r = 255 * got[i][0][0].get<double>(), want_g = 255 * got[i][0][1].get<double>();
      EXPECT_NEAR(im.rgba[at], want_r, tol) << "Castle at t=" << times[i];
      EXPECT_NEAR(im.rgba[at + 1], want_g, tol) << "Castle at t=" << times[i];
      EXPECT_NEAR(im.rgba[at + 2], want_g, tol) << "Castle at t=" << times[i];
    }
  }
}

TEST_F(BakeWrl, RoundTripPlaysLikeTheDirectBake) {
  if (!fs::exists(tools() + "/node_modules/three")) FAIL() << "the npm tools are missing: run scripts/setup";
  std::string direct = dir_ + "/direct.glb", wrl = dir_ + "/rt.wrl", via = dir_ + "/via.glb";
  ASSERT_EQ(test::run(iface() + " bake " + dir_ + "/head.rig" + anim_ + " -o " + direct).status, 0);
  ASSERT_EQ(test::run(iface() + " bake " + dir_ + "/head.rig" + anim_ + " -o " + wrl + " --loop").status, 0);
  auto conv = test::run(iface() + " convert " + wrl + " -o " + via);
  ASSERT_EQ(conv.status, 0) << conv.err;
  // The meshes are played at their paces (ScalarInterpolator -> Coordinate- and
  // NormalInterpolators), and the conversion carries them: none is reported as not carried.
  EXPECT_NE(test::readText(wrl).find("_pace ScalarInterpolator"), std::string::npos);
  EXPECT_EQ(conv.err.find("driven by something other than a TimeSensor"), std::string::npos) << conv.err;
  EXPECT_EQ(validatorErrors(via), 0);
  json a = inspect(direct, "--world 0.5,1.5,2.5,3.9");
  json b = inspect(via, "--world 0.5,1.5,2.5,3.9");
  ASSERT_EQ(a["world"].size(), 4u);
  // The two reductions add up: weights within 0.001 (times offsets up to about 0.3) plus points
  // within 1e-4 of the face's size (0.00035) plus rotations within 0.0005 rad (times about 1.5):
  // 0.0014 scene units at most. The plain .wrl holds each moving mesh as parts (the seam points in
  // each part that holds them), so the two files' vertices are compared as sets: every vertex of
  // either is within that distance of a vertex of the other, at each time.
  for (std::size_t i = 0; i < 4; ++i) {
    auto cloud = [&](const json& meshes) {
      std::vector<Vec3> v;
      for (auto it = meshes.begin(); it != meshes.end(); ++it)
        for (std::size_t k = 0; k + 2 < it.value().size(); k += 3)
          v.push_back({it.value()[k].get<float>(), it.value()[k + 1].get<float>(), it.value()[k + 2].get<float>()});
      return v;
    };
    const std::vector<Vec3> x = cloud(a["world"][i]["meshes"]), y = cloud(b["world"][i]["meshes"]);
    ASSERT_GT(x.size(), 5000u);
    ASSERT_GT(y.size(), 5000u);
    // Nearest neighbours through a grid of 0.0014-unit cells.
    const double cell = 0.0014;
    auto cellOf = [&](const Vec3& p) {
      return std::array<long, 3>{std::lround(std::floor(p.x / cell)), std::lround(std::floor(p.y / cell)),
                                 std::lround(std::floor(p.z / cell))};
    };
    auto farthest = [&](const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
      std::map<std::array<long, 3>, std::vector<Vec3>> grid;
      for (const Vec3& p : to) grid[cellOf(p)].push_back(p);
      double worst = 0;
      for (const Vec3& p : from) {
        double best = 1e30;
        const auto c = cellOf(p);
        for (long dx = -1; dx <= 1; ++dx)
          for (long dy = -1; dy <= 1; ++dy)
            for (long dz = -1; dz <= 1; ++dz) {
              auto g = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
              if (g == grid.end()) continue;
              for (const Vec3& q : g->second) best = std::min<double>(best, length(p - q));
            }
        worst = std::max(worst, best);
      }
      return worst;
    };
    EXPECT_LE(farthest(x, y), 0.0014) << "at t=" << a["world"][i]["time"];
    EXPECT_LE(farthest(y, x), 0.0014) << "at t=" << a["world"][i]["time"];
  }
}

// ---------------------------------------------------------------- real files with interpolators

TEST(VrmlAnimationIn, CorpusFilesPlayLikeTheirVrml) {
  IFACE_REQUIRE_SHARED();
  if (!fs::exists(tools() + "/node_modules/three")) FAIL() << "the npm tools are missing: run scripts/setup";
  std::string corpus = test::sharedDir() + "/corpus";
  std::set<std::string> not_valid;
  {
    std::ifstream ex(test::sourceDir() + "/tests/corpus/expectations.tsv");
    for (std::string line; std::getline(ex, line);) {
      if (line.empty() || line[0] == '#') continue;
      auto c = line.find('\t');
      std::string kind = line.substr(c + 1, line.find('\t', c + 1) - c - 1);
      if (kind != "counts" && kind != "inline") not_valid.insert(line.substr(0, c));
    }
  }
  std::ifstream manifest(corpus + "/MANIFEST.tsv");
  std::string line;
  std::getline(manifest, line);
  std::string dir = test::tempDir("corpus_anim");
  int checked = 0, animated = 0;
  while (std::getline(manifest, line)) {
    std::vector<std::string> col;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) col.push_back(c);
    if (col.size() < 13 || col[12] == "0" || not_valid.count(col[0])) continue;
    SCOPED_TRACE(col[0]);
    std::string path = corpus + "/" + col[0];
    std::string glb = dir + "/" + std::to_string(checked) + ".glb";
    auto conv = test::run(iface() + " convert '" + path + "' -o " + glb);
    ASSERT_EQ(conv.status, 0) << conv.err;
    ++checked;
    EXPECT_EQ(validatorErrors(glb), 0);
    DiagnosticSink sink;
    auto parsed = parseVrmlFile(path, ParseOptions{}, sink);
    auto still = expandPrototypes(*parsed, sink);
    // The clips: one per TimeSensor (named by its DEF name). A file whose sensors take turns on the
    // same nodes (walk, run, jump) is played one clip at a time; otherwise all together.
    std::map<std::string, double> cycles;  // sensor DEF name -> cycleInterval (seconds)
    double shortest = 1e9;
    for (const Statement& st : still->root.statements)
      if (st.kind == Statement::Kind::kRoute && st.route->from && st.route->from->type->name == "TimeSensor") {
        double c = st.route->from->value("cycleInterval").asTime();
        cycles[st.route->from->def_name] = c;
        shortest = std::min(shortest, c);
      }
    json clips = inspect(glb, "")["animations"];
    if (clips.empty()) continue;
    ++animated;
    std::vector<std::pair<int, std::string>> runs;  // (clip index or -1 for all, sensor name)
    if (clips.size() == 1) {
      runs.push_back({-1, ""});
    } else {
      for (std::size_t c = 0; c < clips.size(); ++c) {
        std::string name = clips[c]["name"];
        // A clip of sensors that run together from load is named "A+B+...".
        std::stringstream parts(name);
        for (std::string part; std::getline(parts, part, '+');)
          ASSERT_TRUE(cycles.count(part)) << "clip " << name << ": " << part << " is no TimeSensor of the file";
        runs.push_back({static_cast<int>(c), name});
      }
    }
    for (const auto& [clip, sensor] : runs) {
      double cycle = shortest;
      if (!sensor.empty()) {
        cycle = 1e9;
        std::stringstream parts(sensor);
        for (std::string part; std::getline(parts, part, '+');) cycle = std::min(cycle, cycles[part]);
      }
      if (cycle <= 0 || cycle >= 1e9) continue;
      // Within the first cycle (no clip wraps).
      std::vector<double> times = {0.3 * cycle, 0.6 * cycle, 0.9 * cycle};
      std::string args = "--world " + std::to_string(times[0]) + "," + std::to_string(times[1]) + "," +
                         std::to_string(times[2]);
      if (clip >= 0) args += " --clip " + std::to_string(clip);
      json got = inspect(glb, args);
      for (std::size_t i = 0; i < times.size(); ++i) {
        auto moving = expandPrototypes(*parsed, sink);
        animateTo(*moving, times[i], sensor);
        auto flat = worldMeshes(*still, *moving, true), split = worldMeshes(*still, *moving, false);
        auto expect = flat;
        // three.js traverses the meshes depth first in scene order, as the VRML file lists them.
        std::vector<std::vector<double>> have;
        for (const auto& m : got["world"][i]["ordered"]) have.push_back(m.get<std::vector<double>>());
        ASSERT_EQ(have.size(), expect.size()) << "at t=" << times[i];
        for (std::size_t m = 0; m < expect.size(); ++m) {
          // The exporter shares flat faces' vertices unless the file animates Coordinates.
          if (m < split.size() && have[m].size() == split[m].size() * 3) expect[m] = split[m];
          ASSERT_EQ(have[m].size(), expect[m].size() * 3) << "mesh " << m;
          double worst = 0, size = 1e-9;
          for (std::size_t v = 0; v < expect[m].size(); ++v) {
            Vec3 h(static_cast<float>(have[m][3 * v]), static_cast<float>(have[m][3 * v + 1]),
                   static_cast<float>(have[m][3 * v + 2]));
            worst = std::max<double>(worst, length(h - expect[m][v]));
            size = std::max<double>(size, length(expect[m][v]));
          }
          // Float arithmetic on both sides.
          EXPECT_LE(worst, 2e-3 * std::max(1.0, size)) << "mesh " << m << " clip '" << sensor << "' at t=" << times[i];
        }
      }
    }
  }
  std::printf("\ncorpus files with interpolators: %d converted, %d with animations compared\n", checked, animated);
  EXPECT_GT(animated, 10);
}

}  // namespace
}  // namespace iface
