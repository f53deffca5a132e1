// glTF files checked by independent tools, as a user's viewer would read them: the Khronos
// glTF-Validator (zero errors) and three.js's GLTFLoader (targets, names, sampled animation).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "support/test_support.h"

namespace iface {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string tools() { return test::sourceDir() + "/tools/node"; }

bool toolsPresent() { return fs::exists(tools() + "/node_modules/gltf-validator") && fs::exists(tools() + "/node_modules/three"); }

#define REQUIRE_TOOLS()                                                                            \
  do {                                                                                             \
    if (!toolsPresent()) FAIL() << "the npm tools are missing: run scripts/setup (it installs them)"; \
  } while (0)

// Validates files; returns one report per file.
std::vector<json> validate(const std::vector<std::string>& files) {
  std::vector<json> out;
  for (std::size_t i = 0; i < files.size(); i += 200) {
    std::string cmd = "node " + tools() + "/validate.mjs";
    for (std::size_t k = i; k < files.size() && k < i + 200; ++k) cmd += " '" + files[k] + "'";
    auto r = test::run(cmd);
    std::stringstream ss(r.out);
    for (std::string line; std::getline(ss, line);)
      if (!line.empty()) out.push_back(json::parse(line));
  }
  return out;
}

json inspect(const std::string& file, const std::string& extra = "") {
  auto r = test::run("node " + tools() + "/inspect.mjs '" + file + "' " + extra);
  EXPECT_EQ(r.status, 0) << r.err;
  return json::parse(r.out.empty() ? "{}" : r.out);
}

std::string iface() { return test::ifaceBinary(); }

// A small rig: a triangle face with three expressions (a, b move points, t turns the head).
class ToolsRig : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::tempDir("gltf_tools_rig");
    auto face = [](int moved, const char* rot) {
      std::string p;
      for (int i = 0; i < 4; ++i) p += std::to_string(i) + (i == moved ? " 1 0, " : " 0 0, ");
      return std::string("#VRML V2.0 utf8\nDEF Head Transform { center 0 -1 0 rotation ") + rot +
             " children Shape { geometry IndexedFaceSet { coord DEF C Coordinate { point [ " + p +
             "0 5 0 ] } coordIndex [ 0 1 4 -1 1 2 4 -1 2 3 4 -1 ] } } }\n";
    };
    test::writeText(dir_ + "/canonical.wrl", face(-1, "0 0 1 0"));
    test::writeText(dir_ + "/a.wrl", face(0, "0 0 1 0"));
    test::writeText(dir_ + "/b.wrl", face(2, "0 0 1 0"));
    test::writeText(dir_ + "/t.wrl", face(-1, "0 1 0 0.5"));
    test::writeText(dir_ + "/order.txt", "a\nb\nt\n");
    ASSERT_EQ(test::run(iface() + " extract --dir " + dir_ + " -o " + dir_ + "/f.rig").status, 0);
    test::writeText(dir_ + "/x.act",
                    "Action A 0 inf 0\n  a 0 1 inf 0 linear 0 0 2 1 4 -1\n  b 0 0 inf 0 sine 0.5 0.5 0 0.5\n"
                    "  t 0 0 inf 0 linear 0 0 4 1\n");
    test::writeText(dir_ + "/s.script", "group g alpha 0\nat 0 start A in g\n");
    anim_ = " --actions " + dir_ + "/x.act --script " + dir_ + "/s.script --fps 10 --duration 4";
  }
  std::string dir_, anim_;
};

TEST_F(ToolsRig, ThreeJsPlaysWhatIfaceWeightsPrints) {
  REQUIRE_TOOLS();
  std::string glb = dir_ + "/f.glb";
  auto bake = test::run(iface() + " bake " + dir_ + "/f.rig" + anim_ + " -o " + glb);
  ASSERT_EQ(bake.status, 0) << bake.err;
  auto v = validate({glb});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0]["errors"], 0) << v[0].dump();
  auto w = test::run(iface() + " weights " + dir_ + "/f.rig" + anim_ + " --json");
  ASSERT_EQ(w.status, 0) << w.err;
  json weights = json::parse(w.out);
  // Sample at every frame time and halfway between frames.
  std::string times;
  std::vector<double> ts;
  for (double t = 0; t <= 4.0001; t += 0.05) {
    ts.push_back(t);
    times += (times.empty() ? "" : ",") + std::to_string(t);
  }
  json got = inspect(glb, "--times " + times);
  ASSERT_EQ(got["meshes"].size(), 1u);
  // Only the expressions that move the mesh are its targets: a and b, not the head turn t.
  EXPECT_EQ(got["meshes"][0]["morphTargets"], 2);
  EXPECT_EQ(got["meshes"][0]["targetNames"], json::array({"a", "b"}));
  const auto& frames = weights["frames"];
  const double tol = 0.001 + 1e-6;  // the reduction tolerance (weight)
  for (std::size_t i = 0; i < ts.size(); ++i) {
    double t = ts[i];
    // iface weights at t: exact at frames, linear between them (what LINEAR sampling means).
    double f = t * 10;
    std::size_t f0 = static_cast<std::size_t>(std::floor(f + 1e-9));
    std::size_t f1 = std::min(f0 + 1, frames.size() - 1);
    double u = f - static_cast<double>(f0);
    const auto& sample = got["samples"][i];
    for (std::size_t k = 0; k < 2; ++k) {  // targets a, b are the rig's expressions 0 and 1
      double a = frames[f0]["weights"][k], b = frames[f1]["weights"][k];
      double expect = a + (b - a) * (u < 1e-9 ? 0 : u);
      EXPECT_NEAR(sample["weights"][k].get<double>(), expect, tol) << "t=" << t << " target " << k;
    }
  }
  // The head's rotation: t's weight times 0.5 rad about Y; at t = 2 s the weight is 0.5: 0.25 rad.
  const auto& q = got["samples"][40]["nodes"]["Head"]["quaternion"];
  EXPECT_NEAR(2 * std::asin(q[1].get<double>()), 0.25, 1e-3);
}

// The JSON chunk of a .glb's bytes (header 12 bytes, then the chunk's length and type).
json glbDoc(const std::string& bytes) {
  std::uint32_t json_len = 0;
  if (bytes.size() >= 20) std::memcpy(&json_len, bytes.data() + 12, 4);
  return json::parse(bytes.substr(20, json_len));
}

json glbJson(const std::string& glb) { return glbDoc(test::readText(glb)); }

// What a viewer draws from the compressed files is what it draws from the plain one: three.js's
// own Draco and meshopt decoders, each mesh's vertices in world space with the morph targets
// applied at the sampled times. Draco keeps the vertex order and 16 bits over the positions'
// range (5 here); meshopt puts positions and deltas on a 14-bit grid over the mesh's extent
// (KHR_mesh_quantization: the grid's scale and origin in a node of its own), weights in [-1, 1] as
// normalized shorts, and reorders the vertices for its codecs (so vertices are matched by place
// at rest first).
TEST_F(ToolsRig, DracoAndMeshoptDecodeToTheSameVertices) {
  REQUIRE_TOOLS();
  const std::vector<double> times = {0, 1, 2.5, 3.3};  // Unit: seconds; a goes 0 -> 1 -> -1
  std::string t;
  for (double x : times) t += (t.empty() ? "" : ",") + std::to_string(x);
  std::map<std::string, json> got;
  for (std::string mode : {"", "--draco", "--meshopt"}) {
    std::string glb = dir_ + "/c" + mode + ".glb";
    auto bake = test::run(iface() + " bake " + dir_ + "/f.rig" + anim_ + " -o " + glb + " " + mode);
    ASSERT_EQ(bake.status, 0) << bake.err;
    EXPECT_EQ(validate({glb})[0]["errors"], 0);
    got[mode] = inspect(glb, "--positions --times " + t + " --world " + t);
  }
  // The meshopt file stores integers: unsigned shorts for the points, shorts for the deltas.
  const json doc = glbJson(dir_ + "/c--meshopt.glb");
  const json& prim = doc["meshes"][0]["primitives"][0];
  EXPECT_EQ(doc["accessors"][prim["attributes"]["POSITION"].get<int>()]["componentType"], 5123);
  EXPECT_EQ(doc["accessors"][prim["targets"][0]["POSITION"].get<int>()]["componentType"], 5122);
  auto flat = [](const json& frame) {
    std::vector<double> v;
    for (const json& m : frame["ordered"])
      for (const json& x : m) v.push_back(x.get<double>());
    return v;
  };
  const std::size_t n = got[""]["meshes"][0]["vertices"].get<std::size_t>();
  ASSERT_GT(n, 0u);
  for (std::string mode : {"--draco", "--meshopt"}) {
    SCOPED_TRACE(mode);
    ASSERT_EQ(got[mode]["meshes"][0]["vertices"], n) << "every vertex is used, none is dropped";
    // Which compressed vertex is which plain one: Draco keeps the order; for meshopt the nearest
    // at rest (the five points of the face are 1 apart, the error a thousandth of that).
    std::vector<double> rest_plain = flat(got[""]["world"][0]), rest = flat(got[mode]["world"][0]);
    ASSERT_EQ(rest.size(), 3 * n);
    std::vector<std::size_t> match(n);
    for (std::size_t i = 0; i < n; ++i) {
      double best = 1e300;
      for (std::size_t j = 0; j < n; ++j) {
        double d = 0;
        for (std::size_t k = 0; k < 3; ++k) d += std::pow(rest[3 * j + k] - rest_plain[3 * i + k], 2);
        if (mode == "--draco" && j != i) continue;
        if (d < best) best = d, match[i] = j;
      }
    }
    for (std::size_t s = 0; s < times.size(); ++s) {
      // The error per component: half a step on the point, half a step on each delta times its
      // weight, and the weight's own rounding times the delta (at most 1 here).
      double wsum = 0;
      for (const json& w : got[""]["samples"][s]["weights"]) wsum += std::abs(w.get<double>());
      const double step = mode == "--draco" ? 5.0 / 65535 : 5.0 / 16383;
      // And the head's turn, whose quaternion meshopt stores in 12 bits: the angle between the two
      // files' rotations at that time, times 6 (the farthest point, 0 5 0, from the centre 0 -1 0).
      const json& q0 = got[""]["samples"][s]["nodes"]["Head"]["quaternion"];
      const json& q1 = got[mode]["samples"][s]["nodes"]["Head"]["quaternion"];
      double dot = 0;
      for (std::size_t k = 0; k < 4; ++k) dot += q0[k].get<double>() * q1[k].get<double>();
      const double turn = 2 * std::acos(std::min(1.0, std::abs(dot)));  // Unit: radians
      const double tol = step / 2 * (1 + (mode == "--draco" ? 0 : wsum)) + 2.0 / 32767 + 6 * turn + 1e-6;
      std::vector<double> plain = flat(got[""]["world"][s]), packed = flat(got[mode]["world"][s]);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < 3; ++k)
          EXPECT_NEAR(packed[3 * match[i] + k], plain[3 * i + k], tol) << "t=" << times[s] << " vertex " << i;
    }
    for (std::size_t s = 0; s < times.size(); ++s)
      for (std::size_t k = 0; k < 2; ++k)  // the mesh's targets a and b
        EXPECT_NEAR(got[mode]["samples"][s]["weights"][k].get<double>(), got[""]["samples"][s]["weights"][k].get<double>(),
                    1e-4);
  }
}

// `convert --meshopt` joins the shapes nothing animates by material, in world space (docs/gltf.md,
// "Compression"): three.js draws the same triangles as from the plain file, each with its corners
// in the same turn (a mirrored Transform's triangles are reversed so that they keep facing out)
// and the same normals; the animated shape keeps its node and moves; a large mesh used twice
// stays one mesh with two nodes; --keep-nodes writes the plain file's structure.
TEST(GltfTools, MeshoptJoinsStaticShapesByMaterial) {
  REQUIRE_TOOLS();
  std::string dir = test::tempDir("gltf_merge");
  std::string heights;
  for (int i = 0; i < 400; ++i) heights += (i % 7 == 0 ? "0.3 " : "0 ");
  test::writeText(dir + "/s.wrl",
                  "#VRML V2.0 utf8\n"
                  "DEF Red Material { diffuseColor 1 0 0 }\n"
                  "Transform { translation 1 2 3 rotation 0 1 0 0.7 children [\n"
                  "  Shape { appearance Appearance { material USE Red } geometry IndexedFaceSet {\n"
                  "    coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0 ] } coordIndex [ 0 1 2 3 -1 ] } }\n"
                  "  Transform { scale -1 1 1 translation 0 0 1 children Shape { appearance Appearance { material USE Red }\n"
                  "    geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 2 0 0, 0 2 0 ] } coordIndex [ 0 1 2 -1 ] } } }\n"
                  "] }\n"
                  "Transform { translation 0 -3 0 children Shape { appearance Appearance { material Material { diffuseColor 0 0 1 } }\n"
                  "  geometry Box { size 1 2 3 } } }\n"
                  "DEF Tri Transform { rotation 1 0 0 1.2 children Shape { appearance Appearance { material USE Red }\n"
                  "  geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 0.5 0 0, 0 0.5 0.2 ] } coordIndex [ 0 1 2 -1 ] } } }\n"
                  "Transform { translation 0 0 -2 children USE Tri }\n"
                  "Transform { translation 0 0 -4 scale 2 2 2 children USE Tri }\n"
                  "DEF Mover Transform { children Shape { appearance Appearance { material USE Red } geometry Sphere { radius 0.5 } } }\n"
                  "DEF T TimeSensor { cycleInterval 2 loop TRUE }\n"
                  "DEF P PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 0 4 0 ] }\n"
                  "ROUTE T.fraction_changed TO P.set_fraction\n"
                  "ROUTE P.value_changed TO Mover.set_translation\n"
                  "DEF Big Transform { translation 5 0 0 children Shape { appearance Appearance { material USE Red }\n"
                  "  geometry ElevationGrid { xDimension 20 zDimension 20 xSpacing 0.5 zSpacing 0.5 height [ " + heights + "] } } }\n"
                  "Transform { translation -15 0 0 children USE Big }\n");
  std::map<std::string, json> got;
  for (std::string mode : {"", "--meshopt", "--meshopt --keep-nodes"}) {
    std::string glb = dir + "/s" + std::to_string(got.size()) + ".glb";
    auto r = test::run(iface() + " convert " + dir + "/s.wrl -o " + glb + " -q " + mode);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(validate({glb})[0]["errors"], 0) << mode;
    got[mode] = inspect(glb, "--world 0,0.5 --triangles");
    got[mode]["doc"] = glbJson(glb);
  }
  const json& merged = got["--meshopt"]["doc"];
  // Meshes: the joined static shapes (red and blue: two primitives), the moving sphere, and the
  // elevation grid (400 vertices, more than is copied into each place) once for its two uses.
  ASSERT_EQ(merged["meshes"].size(), 3u);
  std::size_t joined = 0;
  for (const json& m : merged["meshes"])
    if (m.value("name", "") == "merged") joined = m["primitives"].size();
  EXPECT_EQ(joined, 2u);
  std::map<std::size_t, int> uses;
  for (const json& n : merged["nodes"])
    if (n.contains("mesh")) ++uses[n["mesh"].get<std::size_t>()];
  std::multiset<int> counts;
  for (const auto& [mesh, n] : uses) counts.insert(n);
  EXPECT_EQ(counts, (std::multiset<int>{1, 1, 2})) << "each mesh once, the elevation grid twice";
  EXPECT_EQ(got["--meshopt --keep-nodes"]["doc"]["meshes"].size(), got[""]["doc"]["meshes"].size());

  // The same triangles drawn, at rest and with the sphere moved (t = 0.5 s: 1 up). Tolerance: half
  // a 14-bit step of the largest mesh extent (about 21) and the 8-bit normals' error.
  const double tol = 21.0 / 16383, ntol = 0.03;
  for (std::string mode : {"--meshopt", "--meshopt --keep-nodes"}) {
    for (std::size_t s = 0; s < 2; ++s) {
      SCOPED_TRACE(mode + " at " + std::to_string(s * 0.5) + " s");
      const json& a = got[""]["world"][s];
      const json& b = got[mode]["world"][s];
      auto corners = [](const json& f) { return f["triangles"].get<std::vector<double>>(); };
      std::vector<double> pa = corners(a), pb = corners(b);
      std::vector<double> na = a["triangleNormals"].get<std::vector<double>>(), nb = b["triangleNormals"].get<std::vector<double>>();
      ASSERT_EQ(pa.size(), pb.size());
      ASSERT_EQ(na.size(), pa.size());
      ASSERT_EQ(nb.size(), pb.size());
      const std::size_t n = pa.size() / 9;
      ASSERT_GT(n, 1000u);
      std::vector<bool> used(n, false);
      std::size_t unmatched = 0, mirrored = 0;
      for (std::size_t i = 0; i < n; ++i) {
        bool found = false;
        for (std::size_t j = 0; j < n && !found; ++j) {
          if (used[j]) continue;
          // Corner k of a is corner (k + turn) % 3 of b, for one of the three turns.
          for (std::size_t turn = 0; turn < 3 && !found; ++turn) {
            bool same = true;
            for (std::size_t k = 0; k < 3 && same; ++k)
              for (std::size_t c = 0; c < 3 && same; ++c) {
                std::size_t ia = 9 * i + 3 * k + c, ib = 9 * j + 3 * ((k + turn) % 3) + c;
                same = std::abs(pa[ia] - pb[ib]) <= tol && std::abs(na[ia] - nb[ib]) <= ntol;
              }
            if (same) found = used[j] = true;
          }
          // The same corners in the other turn: the triangle faces the other way.
          if (!found) {
            bool reversed = true;
            for (std::size_t k = 0; k < 3 && reversed; ++k)
              for (std::size_t c = 0; c < 3 && reversed; ++c)
                reversed = std::abs(pa[9 * i + 3 * k + c] - pb[9 * j + 3 * ((3 - k) % 3) + c]) <= tol;
            mirrored += reversed;
          }
        }
        unmatched += !found;
      }
      EXPECT_EQ(unmatched, 0u);
      EXPECT_EQ(mirrored, 0u) << "triangles drawn facing the other way";
    }
  }
  // The sphere moves in the joined file as in the plain one: its node kept its animation.
  EXPECT_EQ(got["--meshopt"]["animations"].size(), 1u);
}

TEST(GltfTools, EveryFileTheUnitTestsWriteIsValid) {
  REQUIRE_TOOLS();
  std::string dir = test::tempDir("gltf_unit_outputs");
  auto r = test::run("IFACE_GLTF_TEST_OUT=" + dir + " " + test::binaryDir() + "/tests/gltf/gltf_test");
  ASSERT_EQ(r.status, 0) << r.out;
  std::vector<std::string> files;
  for (const auto& f : fs::directory_iterator(dir))
    if (f.path().extension() == ".glb") files.push_back(f.path().string());
  EXPECT_GE(files.size(), 8u);
  for (const json& v : validate(files)) EXPECT_EQ(v["errors"], 0) << v.dump();
}

// Every valid file of the corpus converts, validator-clean; the counts and the warnings by kind are
// printed.
TEST(GltfTools, CorpusConverts) {
  IFACE_REQUIRE_SHARED();
  REQUIRE_TOOLS();
  std::string corpus = test::sharedDir() + "/corpus";
  std::set<std::string> not_valid;
  std::ifstream ex(test::sourceDir() + "/tests/corpus/expectations.tsv");
  for (std::string line; std::getline(ex, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::string path = line.substr(0, line.find('\t'));
    std::string kind = line.substr(line.find('\t') + 1);
    kind = kind.substr(0, kind.find('\t'));
    if (kind != "counts" && kind != "inline") not_valid.insert(path);
  }
  std::string out = test::tempDir("gltf_corpus");
  std::vector<std::string> files;
  std::map<std::string, int> warnings;
  int converted = 0, failed = 0;
  std::ifstream manifest(corpus + "/MANIFEST.tsv");
  std::string line;
  std::getline(manifest, line);
  int n = 0;
  while (std::getline(manifest, line)) {
    std::string path = line.substr(0, line.find('\t'));
    if (path.empty() || not_valid.count(path)) continue;
    std::string glb = out + "/" + std::to_string(n++) + ".glb";
    auto r = test::run(iface() + " convert '" + corpus + "/" + path + "' -o " + glb);
    if (r.status != 0) {
      ++failed;
      ADD_FAILURE() << path << ": " << r.err;
      continue;
    }
    ++converted;
    files.push_back(glb);
    std::stringstream es(r.err);
    for (std::string w; std::getline(es, w);) {
      auto at = w.find("warning: ");
      if (at == std::string::npos) continue;
      std::string msg = w.substr(at + 9);
      std::string kind = msg.find("is not carried into glTF") != std::string::npos ? msg.substr(0, msg.find(' ')) + " not carried"
                         : msg.find("ROUTE") == 0                                  ? "ROUTE not carried"
                                                                                   : msg.substr(0, 40);
      ++warnings[kind];
    }
  }
  int invalid = 0;
  for (const json& r : validate(files))
    if (r["errors"] != 0) {
      ++invalid;
      ADD_FAILURE() << r.dump();
    }
  std::printf("\ncorpus to glTF: %d files converted, %d failed, %d with validator errors\n", converted, failed, invalid);
  for (const auto& [k, v] : warnings) std::printf("  warnings: %-50s %d\n", k.c_str(), v);
  EXPECT_GT(converted, 300);
}

// Jane, the FaceGen head, with the paper's BLE taken from its morphs, bakes with the demo script.
TEST(GltfTools, JaneBakesWithTheDemoScript) {
  IFACE_REQUIRE_SHARED();
  REQUIRE_TOOLS();
  std::string dir = test::tempDir("gltf_jane");
  std::string src = test::sourceDir();
  ASSERT_EQ(test::run(iface() + " import-tri " + test::sharedDir() + "/faces/facegen/Jane.tri -o " + dir +
                      "/jane --head-rotations 30")
                .status,
            0);
  auto ex = test::run(iface() + " extract --dir " + dir + "/jane --order " + src + "/samples/facegen/jane-ble.txt -o " + dir +
                      "/jane.rig");
  ASSERT_EQ(ex.status, 0) << ex.err;
  auto info = test::run(iface() + " rig info " + dir + "/jane.rig --json");
  ASSERT_EQ(info.status, 0) << info.err;
  std::size_t moved_meshes = 0;
  const json rig_info = json::parse(info.out);
  for (const auto& e : rig_info["expressions"]) moved_meshes += e["meshes"].size();
  ASSERT_GT(moved_meshes, 0u);
  std::string actions;
  for (const auto& e : fs::directory_iterator(src + "/samples/anim"))
    if (e.path().extension() == ".act") actions += " --actions " + e.path().string();
  for (std::string mode : {"", "--draco", "--meshopt"}) {
    std::string glb = dir + "/jane" + mode + ".glb";
    auto bake = test::run(iface() + " bake " + dir + "/jane.rig" + actions + " --expressions " + src +
                          "/samples/anim/expressions.set --script " + src + "/samples/anim/demo.script -o " + glb + " " + mode);
    ASSERT_EQ(bake.status, 0) << bake.err;
    auto v = validate({glb});
    EXPECT_EQ(v[0]["errors"], 0) << v[0].dump();
    json got = inspect(glb, "--times 10");
    // One target per (expression, mesh it moves): the rig's own count of moved meshes.
    std::size_t targets = 0;
    for (const auto& m : got["meshes"]) targets += m["morphTargets"].get<std::size_t>();
    EXPECT_EQ(targets, moved_meshes) << mode;
    EXPECT_EQ(got["animations"][0]["duration"], 60) << mode;
  }
}

// IEC 61966-2-1 section 5.2, written out here (not the library's): sRGB value to linear light and
// back (clamped to 0..1 first, as a framebuffer holds it).
double srgbToLinearRef(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
double linearToSrgbRef(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
}

// Colour morph targets (docs/gltf.md): a quad without a Material (unlit in glTF, so a pixel shows
// the vertex colour itself) whose expression "redden" turns its colours from 0.5 0.5 0.5 to
// 0.8 0.4 0.4 (sRGB), played by a ramp to weight 1 at 2 s and on to -0.5 at 4 s. The validator
// accepts the COLOR_0 targets; three.js in Chromium draws, at each sampled time, the colour
// linear(0.5) + w (linear(0.8 or 0.4) - linear(0.5)), encoded to sRGB, with w from `iface weights`.
TEST(GltfBrowser, ColourMorphTargetsDecodeToTheHandComputedColours) {
  REQUIRE_TOOLS();
  if (!fs::exists(tools() + "/node_modules/playwright-core")) FAIL() << "playwright-core is missing: run scripts/setup";
  if (test::run("command -v chromium").status != 0) FAIL() << "chromium (Debian) is missing: run scripts/setup";
  std::string dir = test::tempDir("gltf_colour_targets");
  auto quad = [](const char* c) {
    return std::string("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { solid FALSE\n"
                       "  coord DEF Q Coordinate { point [ -1 -1 0, 1 -1 0, 1 1 0, -1 1 0 ] }\n"
                       "  color DEF QC Color { color [ ") + c + ", " + c + ", " + c + ", " + c + " ] }\n"
                       "  coordIndex [ 0 1 2 3 -1 ] } }\n";
  };
  test::writeText(dir + "/canonical.wrl", quad("0.5 0.5 0.5"));
  test::writeText(dir + "/redden.wrl", quad("0.8 0.4 0.4"));
  test::writeText(dir + "/order.txt", "redden\n");
  auto ex = test::run(iface() + " extract --dir " + dir + " -o " + dir + "/q.rig");
  ASSERT_EQ(ex.status, 0) << ex.err;
  test::writeText(dir + "/r.act", "Action R 0 inf 0\n  redden 0 0 inf 0 linear 0 0 2 1 4 -0.5\n");
  test::writeText(dir + "/s.script", "group g alpha 0\nat 0 start R in g\n");
  const std::string anim = " --actions " + dir + "/r.act --script " + dir + "/s.script --fps 10 --duration 4";
  const std::string glb = dir + "/q.glb";
  auto bake = test::run(iface() + " bake " + dir + "/q.rig" + anim + " -o " + glb + " -q");
  ASSERT_EQ(bake.status, 0) << bake.err;
  auto v = validate({glb});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0]["errors"], 0) << v[0].dump();
  EXPECT_EQ(v[0]["warnings"], 0) << v[0].dump();
  // The file: one target, with COLOR_0.
  const std::string bytes = test::readText(glb);
  const json doc = glbDoc(bytes);
  ASSERT_EQ(doc["meshes"].size(), 1u);
  const json& prim = doc["meshes"][0]["primitives"][0];
  ASSERT_EQ(prim["targets"].size(), 1u);
  EXPECT_TRUE(prim["targets"][0].contains("COLOR_0")) << prim.dump();
  EXPECT_TRUE(prim["attributes"].contains("COLOR_0"));

  auto w = test::run(iface() + " weights " + dir + "/q.rig" + anim + " --json");
  ASSERT_EQ(w.status, 0) << w.err;
  const json frames = json::parse(w.out)["frames"];
  const std::vector<double> times = {0, 1.05, 2, 3.37, 4};  // Unit: seconds.
  std::string t;
  for (double x : times) t += (t.empty() ? "" : ",") + std::to_string(x);
  auto r = test::run("node " + tools() + "/browser.mjs '" + glb + "' --times " + t + " --size 64");
  ASSERT_EQ(r.status, 0) << r.err;
  json got = json::parse(r.out);
  EXPECT_EQ(got["errors"], json::array()) << "the page reported errors";
  ASSERT_EQ(got["frames"].size(), times.size());
  const double base = srgbToLinearRef(0.5), dr = srgbToLinearRef(0.8) - base, dg = srgbToLinearRef(0.4) - base;
  for (std::size_t i = 0; i < times.size(); ++i) {
    double x = times[i] * 10;
    std::size_t f0 = static_cast<std::size_t>(std::floor(x + 1e-9)), f1 = std::min(f0 + 1, frames.size() - 1);
    double u = x - static_cast<double>(f0);
    double a = frames[f0]["weights"][0], b = frames[f1]["weights"][0];
    double wt = a + (b - a) * u;
    const json& c = got["frames"][i]["centre"];
    // 8-bit output: within 1.5 steps (rounding, and the 0.001 weight reduction tolerance).
    EXPECT_NEAR(c[0].get<double>(), 255 * linearToSrgbRef(base + wt * dr), 1.5) << "t=" << times[i] << " w=" << wt;
    EXPECT_NEAR(c[1].get<double>(), 255 * linearToSrgbRef(base + wt * dg), 1.5) << "t=" << times[i] << " w=" << wt;
    EXPECT_NEAR(c[2].get<double>(), 255 * linearToSrgbRef(base + wt * dg), 1.5) << "t=" << times[i] << " w=" << wt;
  }
  // The hand values at the ramp's ends: weight 0 is the canonical 0.5 (128), weight 1 at 2 s the
  // expression's 0.8 0.4 0.4 (204, 102), weight -0.5 at 4 s linear 0.214041 - 0.194893 = 0.019148
  // red (0.1480 encoded: 37.7) and 0.214041 + 0.040586 = 0.254627 green (0.5416: 138.1).
  EXPECT_NEAR(got["frames"][0]["centre"][0].get<double>(), 127.5, 1.5);
  EXPECT_NEAR(got["frames"][2]["centre"][0].get<double>(), 204, 1.5);
  EXPECT_NEAR(got["frames"][2]["centre"][1].get<double>(), 102, 1.5);
  EXPECT_NEAR(got["frames"][4]["centre"][0].get<double>(), 37.7, 1.5);
  EXPECT_NEAR(got["frames"][4]["centre"][1].get<double>(), 138.1, 1.5);
}

// The floats of an accessor of a .glb (tightly packed, no sparse part): the JSON chunk's
// accessor and buffer view read by hand (glTF 2.0 sections 3.6 and 4.4.3).
std::vector<float> accessorFloats(const std::string& glb, const json& doc, int accessor) {
  std::uint32_t json_len = 0;
  std::memcpy(&json_len, glb.data() + 12, 4);
  const std::size_t bin = 20 + json_len + 8;  // the BIN chunk's data
  const json& a = doc["accessors"][static_cast<std::size_t>(accessor)];
  const json& v = doc["bufferViews"][a["bufferView"].get<std::size_t>()];
  const std::size_t comps = a["type"] == "SCALAR" ? 1 : a["type"] == "VEC3" ? 3 : 4;
  const std::size_t at = bin + v.value("byteOffset", 0u) + a.value("byteOffset", 0u);
  std::vector<float> out(a["count"].get<std::size_t>() * comps);
  std::memcpy(out.data(), glb.data() + at, out.size() * 4);
  return out;
}

// Material colour deltas (docs/gltf.md): a Material's diffuse and emissive colours change
// (0.5 0.5 0.5 to 0.8 0.4 0.4, and black to 0.2 0.1 0, sRGB), and the bake animates them through
// KHR_animation_pointer: baseColorFactor and emissiveFactor in linear light. At every key the
// value is the hand-computed linear(0.5) + w (linear(0.8) - linear(0.5)) (and w linear(0.2) ...)
// with w the weight `iface weights` gives at that frame. The validator accepts the file.
TEST(GltfTools, MaterialColourDeltasArePointerChannels) {
  REQUIRE_TOOLS();
  std::string dir = test::tempDir("gltf_material_colours");
  auto face = [](const char* diffuse, const char* emissive) {
    return std::string("#VRML V2.0 utf8\nShape { appearance Appearance { material DEF M Material { diffuseColor ") + diffuse +
           " emissiveColor " + emissive +
           " } }\n  geometry IndexedFaceSet { coord DEF Q Coordinate { point [ -1 -1 0, 1 -1 0, 1 1 0, -1 1 0 ] }\n"
           "  coordIndex [ 0 1 2 3 -1 ] } }\n";
  };
  test::writeText(dir + "/canonical.wrl", face("0.5 0.5 0.5", "0 0 0"));
  test::writeText(dir + "/redden.wrl", face("0.8 0.4 0.4", "0.2 0.1 0"));
  test::writeText(dir + "/order.txt", "redden\n");
  ASSERT_EQ(test::run(iface() + " extract --dir " + dir + " -o " + dir + "/m.rig").status, 0);
  test::writeText(dir + "/r.act", "Action R 0 inf 0\n  redden 0 0 inf 0 linear 0 0 2 1 4 -0.5\n");
  test::writeText(dir + "/s.script", "group g alpha 0\nat 0 start R in g\n");
  const std::string anim = " --actions " + dir + "/r.act --script " + dir + "/s.script --fps 10 --duration 4";
  const std::string glb = dir + "/m.glb";
  auto bake = test::run(iface() + " bake " + dir + "/m.rig" + anim + " -o " + glb + " -q");
  ASSERT_EQ(bake.status, 0) << bake.err;
  auto v = validate({glb});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0]["errors"], 0) << v[0].dump();
  auto w = test::run(iface() + " weights " + dir + "/m.rig" + anim + " --json");
  ASSERT_EQ(w.status, 0) << w.err;
  const json frames = json::parse(w.out)["frames"];

  const std::string bytes = test::readText(glb);
  const json doc = glbDoc(bytes);
  ASSERT_EQ(doc["animations"].size(), 1u);
  const json& a = doc["animations"][0];
  const double base = srgbToLinearRef(0.5), dr = srgbToLinearRef(0.8) - base, dg = srgbToLinearRef(0.4) - base;
  std::set<std::string> pointers;
  std::size_t checked = 0;
  for (const json& ch : a["channels"]) {
    ASSERT_EQ(ch["target"]["path"], "pointer");
    const std::string ptr = ch["target"]["extensions"]["KHR_animation_pointer"]["pointer"];
    pointers.insert(ptr);
    const json& sampler = a["samplers"][ch["sampler"].get<std::size_t>()];
    const std::vector<float> t = accessorFloats(bytes, doc, sampler["input"]);
    const std::vector<float> out = accessorFloats(bytes, doc, sampler["output"]);
    const bool diffuse = ptr == "/materials/0/pbrMetallicRoughness/baseColorFactor";
    const std::size_t comps = diffuse ? 4 : 3;
    ASSERT_EQ(out.size(), t.size() * comps) << ptr;
    ASSERT_GE(t.size(), 3u) << ptr;  // the ramp's corners at least: 0, 2 and 4 s
    for (std::size_t k = 0; k < t.size(); ++k) {
      const std::size_t f = static_cast<std::size_t>(std::lround(t[k] * 10));
      ASSERT_LT(f, frames.size());
      const double wt = frames[f]["weights"][0];
      if (diffuse) {
        EXPECT_NEAR(out[4 * k], base + wt * dr, 1e-5) << "t=" << t[k];
        EXPECT_NEAR(out[4 * k + 1], base + wt * dg, 1e-5) << "t=" << t[k];
        EXPECT_NEAR(out[4 * k + 2], base + wt * dg, 1e-5) << "t=" << t[k];
        EXPECT_EQ(out[4 * k + 3], 1.0f);  // alpha = 1 - transparency
      } else {
        // Emissive: black + w linear(0.2 0.1 0); clamped at 0 where w < 0.
        EXPECT_NEAR(out[3 * k], std::max(0.0, wt * srgbToLinearRef(0.2)), 1e-5) << "t=" << t[k];
        EXPECT_NEAR(out[3 * k + 1], std::max(0.0, wt * srgbToLinearRef(0.1)), 1e-5) << "t=" << t[k];
        EXPECT_EQ(out[3 * k + 2], 0.0f);
      }
      ++checked;
    }
  }
  EXPECT_EQ(pointers, (std::set<std::string>{"/materials/0/pbrMetallicRoughness/baseColorFactor", "/materials/0/emissiveFactor"}));
  EXPECT_GE(checked, 6u);
  EXPECT_TRUE(std::find(doc["extensionsUsed"].begin(), doc["extensionsUsed"].end(), "KHR_animation_pointer") !=
              doc["extensionsUsed"].end());
  // three.js plays the channels (GLTFLoader with Needle's KHR_animation_pointer plugin, as a
  // viewer adds it): the material's colours at times between frames are the hand-computed ones,
  // with the weight `iface weights` gives interpolated between its frames, within the colour
  // keys' reduction (1/512) and what the weight tolerance (0.001) moves a colour.
  const std::vector<double> times = {0, 0.75, 2, 2.95, 3.6};  // Unit: seconds.
  std::string list;
  for (double t : times) list += (list.empty() ? "" : ",") + std::to_string(t);
  const json played = inspect(glb, "--materials " + list);
  ASSERT_EQ(played["materials"].size(), times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double x = times[i] * 10;
    const std::size_t f0 = static_cast<std::size_t>(std::floor(x + 1e-9)), f1 = std::min(f0 + 1, frames.size() - 1);
    const double u = x - static_cast<double>(f0);
    const double w0 = frames[f0]["weights"][0], w1 = frames[f1]["weights"][0];
    const double wt = w0 + (w1 - w0) * u;
    const double tol = 1.0 / 512 + 0.002;
    const json& m = played["materials"][i]["materials"];
    ASSERT_EQ(m.size(), 1u);
    EXPECT_NEAR(m[0]["color"][0].get<double>(), base + wt * dr, tol) << "three.js at t=" << times[i];
    EXPECT_NEAR(m[0]["color"][1].get<double>(), base + wt * dg, tol) << "three.js at t=" << times[i];
    EXPECT_NEAR(m[0]["color"][2].get<double>(), base + wt * dg, tol) << "three.js at t=" << times[i];
    EXPECT_NEAR(m[0]["emissive"][0].get<double>(), std::max(0.0, wt * srgbToLinearRef(0.2)), tol) << "three.js at t=" << times[i];
    EXPECT_NEAR(m[0]["emissive"][1].get<double>(), std::max(0.0, wt * srgbToLinearRef(0.1)), tol) << "three.js at t=" << times[i];
  }
  // At 2 s (weight 1) the face's full colour, by hand: linear(0.8) and linear(0.4).
  EXPECT_NEAR(played["materials"][2]["materials"][0]["color"][0].get<double>(), srgbToLinearRef(0.8), 0.003);
  EXPECT_NEAR(played["materials"][2]["materials"][0]["color"][1].get<double>(), srgbToLinearRef(0.4), 0.003);
  // Compressed with meshopt, the VEC4 base colour output keeps its four components (it was cut
  // to three once: ACCESSOR_TOO_LONG).
  const std::string packed = dir + "/m-meshopt.glb";
  ASSERT_EQ(test::run(iface() + " bake " + dir + "/m.rig" + anim + " -o " + packed + " -q --meshopt").status, 0);
  auto vm = validate({packed});
  ASSERT_EQ(vm.size(), 1u);
  EXPECT_EQ(vm[0]["errors"], 0) << vm[0].dump();
  // And three.js plays it alike (the output decoded through EXT_meshopt_compression, whose
  // animation outputs are quantized: within a step of 16 bits).
  const json packed_played = inspect(packed, "--materials " + list);
  ASSERT_EQ(packed_played["materials"].size(), times.size());
  for (std::size_t i = 0; i < times.size(); ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(packed_played["materials"][i]["materials"][0]["color"][c].get<double>(),
                  played["materials"][i]["materials"][0]["color"][c].get<double>(), 1.0 / 32768)
          << "--meshopt, three.js at t=" << times[i];
}

// A real web browser plays the baked sample head: Debian's Chromium (through playwright-core)
// loads each .glb with three.js, as a web viewer does, with the Draco and meshopt decoders a viewer
// registers, plays the clip and draws it with WebGL. The weights it applies at times between frames
// are `iface weights` interpolated within the reduction tolerance, the face covers the frame, and
// it moves.
TEST(GltfBrowser, ChromiumPlaysTheBakedSampleHead) {
  REQUIRE_TOOLS();
  if (!fs::exists(tools() + "/node_modules/playwright-core")) FAIL() << "playwright-core is missing: run scripts/setup";
  if (test::run("command -v chromium").status != 0) FAIL() << "chromium (Debian) is missing: run scripts/setup";
  std::string dir = test::tempDir("gltf_browser");
  std::string src = test::sourceDir();
  ASSERT_EQ(test::run(iface() + " extract --dir " + test::binaryDir() + "/samples/head -o " + dir + "/head.rig").status, 0);
  std::string anim;
  for (const auto& e : fs::directory_iterator(src + "/samples/anim"))
    if (e.path().extension() == ".act") anim += " --actions " + e.path().string();
  anim += " --expressions " + src + "/samples/anim/expressions.set --script " + src +
          "/samples/anim/demo.script --fps 30 --duration 4";
  auto w = test::run(iface() + " weights " + dir + "/head.rig" + anim + " --json");
  ASSERT_EQ(w.status, 0) << w.err;
  const json frames = json::parse(w.out)["frames"];
  const std::vector<std::string> names = json::parse(w.out)["names"];
  const std::vector<double> times = {0.5, 1.27, 2.05, 3.9};  // Unit: seconds; most between frames.
  double plain_covered = -1;
  for (std::string mode : {"", "--draco", "--meshopt"}) {
    SCOPED_TRACE("bake " + mode);
    std::string glb = dir + "/head" + mode + ".glb";
    ASSERT_EQ(test::run(iface() + " bake " + dir + "/head.rig" + anim + " -o " + glb + " -q " + mode).status, 0);
    // Validator-clean, the colour targets (COLOR_0 on the skin, ears and neck) included.
    auto v = validate({glb});
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0]["errors"], 0) << v[0].dump();
    std::string t;
    for (double x : times) t += (t.empty() ? "" : ",") + std::to_string(x);
    auto r = test::run("node " + tools() + "/browser.mjs '" + glb + "' --times " + t + " --shots " + dir + "/shots" + mode);
    ASSERT_EQ(r.status, 0) << r.err;
    json got = json::parse(r.out);
    EXPECT_EQ(got["errors"], json::array()) << "the page reported errors";
    EXPECT_EQ(got["animations"], 1);
    ASSERT_EQ(got["frames"].size(), times.size());
    for (std::size_t i = 0; i < times.size(); ++i) {
      const json& f = got["frames"][i];
      // iface weights at t: the frames around it, linearly (LINEAR sampling), within 0.001 (the
      // weight reduction tolerance) plus meshopt's 16-bit weight quantization where used.
      double x = times[i] * 30;
      std::size_t f0 = static_cast<std::size_t>(std::floor(x + 1e-9)), f1 = std::min(f0 + 1, frames.size() - 1);
      double u = x - static_cast<double>(f0);
      const json& a = frames[f0]["weights"];
      const json& b = frames[f1]["weights"];
      // The targets by name: the 10 expressions that move points (7 others are rigid) and the 3
      // vascular ones that recolour the skin, ears and neck (COLOR_0 targets).
      EXPECT_EQ(f["weights"].size(), 13u);
      for (std::size_t k = 0; k < a.size(); ++k) {
        const std::string name = names[k];
        if (!f["weights"].contains(name)) continue;
        double expect = a[k].get<double>() + (b[k].get<double>() - a[k].get<double>()) * u;
        EXPECT_NEAR(f["weights"][name].get<double>(), expect, 0.001 + 1e-4) << "t=" << times[i] << " target " << name;
      }
      // The face fills a good part of the frame; the compressed files draw the same face.
      double covered = f["covered"];
      EXPECT_GT(covered, 0.05) << "t=" << times[i];
      EXPECT_LT(covered, 0.9) << "t=" << times[i];
      if (mode.empty() && i == 0) plain_covered = covered;
      if (!mode.empty() && i == 0) {
        EXPECT_NEAR(covered, plain_covered, 0.005);
      }
      // And it moves: frames drawn at different times differ.
      if (i > 0) {
        EXPECT_GT(f["changed"].get<double>(), 0.002) << "t=" << times[i];
      }
    }
  }
}

}  // namespace
}  // namespace iface
