// Legacy content through the `iface` command: VRML 1.0 files converted, rendered and upgraded
// (the upgrade checked by `iface check` and by Castle's tovrmlx3d, an independent reader), and
// whole trees converted in batches: report, resume, a killed run, shards.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace iface {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string iface() { return test::ifaceBinary(); }

bool haveCastle() { return test::run("command -v tovrmlx3d").status == 0; }

// Every VRML 1.0 node type in one file (the 36 of the 1.0C specification).
const char* kAllTypes1 =
    "#VRML V1.0 ascii\n"
    "Separator {\n"
    "  Info { string \"all node types\" }\n"
    "  PerspectiveCamera { position 0 0 10 }\n"
    "  OrthographicCamera { position 0 0 20 height 4 }\n"
    "  DirectionalLight { direction 0 0 -1 }\n"
    "  PointLight { location 0 5 0 }\n"
    "  SpotLight { location 0 0 5 }\n"
    "  ShapeHints { vertexOrdering COUNTERCLOCKWISE shapeType SOLID creaseAngle 0.8 }\n"
    "  Material { diffuseColor [1 0 0, 0 1 0] }\n"
    "  MaterialBinding { value PER_FACE }\n"
    "  NormalBinding { value PER_VERTEX_INDEXED }\n"
    "  Normal { vector [0 0 1] }\n"
    "  Coordinate3 { point [0 0 0, 1 0 0, 1 1 0, 0 1 0] }\n"
    "  TextureCoordinate2 { point [0 0, 1 0, 1 1, 0 1] }\n"
    "  Texture2 { image 2 1 1 0xFF 0x00 }\n"
    "  Texture2Transform { rotation 0.5 }\n"
    "  IndexedFaceSet { coordIndex [0 1 2 -1, 0 2 3 -1] normalIndex [0 0 0 -1, 0 0 0 -1] }\n"
    "  Texture2 { }\n"
    "  MaterialBinding { value OVERALL }\n"
    "  IndexedLineSet { coordIndex [0 1 2 3] }\n"
    "  PointSet { numPoints 2 }\n"
    "  TransformSeparator { Transform { translation 2 0 0 scaleFactor 2 2 2 } Cube { } }\n"
    "  Group { Translation { translation 0 3 0 } Sphere { } }\n"
    "  Rotation { rotation 0 1 0 0.5 }\n"
    "  Scale { scaleFactor 1 2 1 }\n"
    "  MatrixTransform { matrix 1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1 }\n"
    "  Cone { } Cylinder { }\n"
    "  FontStyle { family TYPEWRITER } AsciiText { string \"hi\" }\n"
    "  WWWAnchor { name \"other.wrl\" Cube { } }\n"
    "  WWWInline { name \"part.wrl\" }\n"
    "  Switch { whichChild 0 Cube { } }\n"
    "}\n";

// LOD in a file of its own: tovrmlx3d 4.2 rejects VRML97 LODs, so the file with the other 35
// types is checked by it too.
const char* kLod1 = "#VRML V1.0 ascii\nLOD { range [5] Cube { } Sphere { } }\n";

// The corpus's VRML 1.0 files, by MANIFEST.tsv's first_line column.
std::vector<std::string> corpusVrml1() {
  std::vector<std::string> out;
  std::string corpus = test::sharedDir() + "/corpus";
  std::ifstream m(corpus + "/MANIFEST.tsv");
  for (std::string line; std::getline(m, line);) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, '\t');) c.push_back(f);
    if (c.size() > 3 && c[3].rfind("#VRML V1.0", 0) == 0) out.push_back(corpus + "/" + c[0]);
  }
  return out;
}

class Vrml1Cli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::tempDir("legacy_vrml1"); }
  // fmt upgrades, check and tovrmlx3d accept the upgrade, convert and render accept the input.
  void upgradeConvertRender(const std::string& in, const std::string& tag) {
    SCOPED_TRACE(in);
    std::string wrl = dir_ + "/" + tag + ".wrl";
    auto fmt = test::run(iface() + " fmt '" + in + "' -o " + wrl);
    ASSERT_EQ(fmt.status, 0) << fmt.err;
    auto check = test::run(iface() + " check " + wrl);
    EXPECT_EQ(check.status, 0) << check.err;
    EXPECT_EQ(test::readText(wrl).rfind("#VRML V2.0 utf8", 0), 0u);
    // tovrmlx3d 4.2 refuses every VRML97 LOD's `level` field (it reads LOD as X3D's, with
    // children), a quirk of the peer tool: files with a LOD are checked by `iface check` alone.
    if (haveCastle() && test::readText(wrl).find("LOD {") == std::string::npos) {
      auto castle = test::run("tovrmlx3d " + wrl + " >/dev/null");
      EXPECT_EQ(castle.err, "") << "tovrmlx3d on the upgraded " << in;
    }
    auto conv = test::run(iface() + " convert '" + in + "' -o " + dir_ + "/" + tag + ".glb");
    EXPECT_EQ(conv.status, 0) << conv.err;
    auto render = test::run(iface() + " render '" + in + "' -o " + dir_ + "/" + tag + ".png --size 48x48");
    EXPECT_EQ(render.status, 0) << render.err;
    // --strict refuses a 1.0 file, as check does.
    auto strict = test::run(iface() + " convert '" + in + "' --strict -o " + dir_ + "/" + tag + "-strict.glb");
    EXPECT_EQ(strict.status, 1);
    EXPECT_THAT(strict.err, HasSubstr("VRML 1.0"));
  }
  std::string dir_;
};

TEST_F(Vrml1Cli, EveryNodeTypeUpgradesConvertsAndRenders) {
  std::string in = dir_ + "/all1.wrl";
  test::writeText(in, kAllTypes1);
  test::writeText(dir_ + "/part.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\n");
  upgradeConvertRender(in, "all");
  std::string lod = dir_ + "/lod1.wrl";
  test::writeText(lod, kLod1);
  upgradeConvertRender(lod, "lod");
}

TEST_F(Vrml1Cli, CorpusFiles) {
  IFACE_REQUIRE_SHARED();
  std::vector<std::string> files = corpusVrml1();
  EXPECT_GE(files.size(), 5u);
  int i = 0;
  for (const std::string& f : files) upgradeConvertRender(f, "c" + std::to_string(i++));
}

// A VRML 1.0 head through the rig: extract reads the 1.0 faces (an unknown node described by its
// fields skipped with a warning), and bake plays one expression into glTF and VRML97. By hand:
// the smile moves point 2 from (1 1 0) to (1 1.5 0); the action fades it in over the first
// second and holds it, so over 2 s the keys are 0, 0.5, 1 with the base, the smile, the smile.
TEST_F(Vrml1Cli, ExtractAndBakeFromVrml1Faces) {
  auto face = [](const char* third) {
    return std::string("#VRML V1.0 ascii\nSeparator {\n  Sparkle { fields [ SFColor tint ] tint 1 0 0 }\n"
                       "  DEF Head Separator {\n    Coordinate3 { point [0 0 0, 1 0 0, ") +
           third + ", 0 1 0] }\n    IndexedFaceSet { coordIndex [0 1 2 -1, 0 2 3 -1] }\n  }\n}\n";
  };
  test::writeText(dir_ + "/canon.wrl", face("1 1 0"));
  test::writeText(dir_ + "/smile.wrl", face("1 1.5 0"));
  auto ex = test::run(iface() + " extract " + dir_ + "/canon.wrl --expr smile=" + dir_ + "/smile.wrl -o " + dir_ + "/h.rig");
  ASSERT_EQ(ex.status, 0) << ex.err;
  EXPECT_THAT(ex.err, HasSubstr("canon.wrl:3:3: warning: unknown VRML 1.0 node type 'Sparkle'"));
  EXPECT_THAT(ex.err, HasSubstr("1 expressions, 1 meshes, 1 moved vertices"));
  test::writeText(dir_ + "/x.act", "Action A 0 inf 0\n  smile 0 1 inf 0 constant 1\n");
  test::writeText(dir_ + "/s.script", "group g1 alpha 0\nat 0 start A in g1\n");
  std::string play = " --actions " + dir_ + "/x.act --script " + dir_ + "/s.script --duration 2 -o ";
  auto gltf = test::run(iface() + " bake " + dir_ + "/h.rig" + play + dir_ + "/h.gltf");
  ASSERT_EQ(gltf.status, 0) << gltf.err;
  nlohmann::json j = nlohmann::json::parse(test::readText(dir_ + "/h.gltf"));
  ASSERT_EQ(j["meshes"].size(), 1u);
  EXPECT_EQ(j["meshes"][0]["primitives"][0]["targets"].size(), 1u);
  EXPECT_EQ(j["meshes"][0]["extras"]["targetNames"], nlohmann::json::parse("[\"smile\"]"));
  EXPECT_EQ(j["animations"][0]["channels"][0]["target"]["path"], "weights");
  auto wrl = test::run(iface() + " bake " + dir_ + "/h.rig" + play + dir_ + "/h.wrl");
  ASSERT_EQ(wrl.status, 0) << wrl.err;
  std::string baked = test::readText(dir_ + "/h.wrl");
  EXPECT_THAT(baked, HasSubstr("key [ 0 .5 1 ]"));
  EXPECT_THAT(baked, HasSubstr("keyValue [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0 0 0, 1 0 0, 1 1.5 0, 0 1 0, 0 0 0, 1 0 0, 1 1.5 0, 0 1 0 ]"));
  EXPECT_EQ(test::run(iface() + " check " + dir_ + "/h.wrl").status, 0);
}

// Lenient by default for the verbs that convert or render, strict for check and with --strict:
// one file with a Cortona node and a Castle field of a standard node (positions counted by hand).
TEST(LenientCli, CheckStrictOthersLenient) {
  std::string dir = test::tempDir("legacy_lenient");
  std::string in = dir + "/ext.wrl";
  test::writeText(in, "#VRML V2.0 utf8\nGroup { children [\n  KbdSensor { keys [ \"a\" ] }\n"
                      "  Transform { normalTexture ImageTexture { url \"n.png\" } children Shape { geometry Box { } } }\n] }\n");
  const std::string node_at = in + ":3:3: ", field_at = in + ":4:15: ";
  auto check = test::run(iface() + " check " + in);
  EXPECT_EQ(check.status, 1);
  EXPECT_THAT(check.err, HasSubstr(node_at + "error: unknown node type 'KbdSensor' (a Cortona extension)"));
  EXPECT_THAT(check.err, HasSubstr(field_at + "error: unknown field 'normalTexture' in Transform (a Castle Game Engine extension)"));
  auto conv = test::run(iface() + " convert " + in + " -o " + dir + "/ext.glb");
  EXPECT_EQ(conv.status, 0) << conv.err;
  EXPECT_THAT(conv.err, HasSubstr(node_at + "warning: unknown node type 'KbdSensor' (a Cortona extension): skipped with its body"));
  EXPECT_THAT(conv.err, HasSubstr(field_at + "warning: unknown field 'normalTexture'"));
  EXPECT_THAT(conv.err, HasSubstr("skipped: 1 node (KbdSensor x1), 1 unknown field"));
  EXPECT_THAT(conv.err, HasSubstr("1 meshes"));  // the Box
  for (const std::string& verb : {std::string("convert ") + in + " --strict -o " + dir + "/strict.glb",
                                  std::string("render ") + in + " --strict -o " + dir + "/strict.png --size 32x32",
                                  std::string("fmt ") + in}) {
    auto r = test::run(iface() + " " + verb);
    EXPECT_EQ(r.status, 1) << verb;
    EXPECT_THAT(r.err, HasSubstr(node_at + "error: unknown node type 'KbdSensor'")) << verb;
  }
  auto render = test::run(iface() + " render " + in + " -o " + dir + "/ext.png --size 32x32");
  EXPECT_EQ(render.status, 0) << render.err;
  EXPECT_TRUE(fs::exists(dir + "/ext.png"));
  // fmt --lenient writes what was kept as strict VRML97.
  auto fmt = test::run(iface() + " fmt --lenient " + in + " -o " + dir + "/kept.wrl");
  EXPECT_EQ(fmt.status, 0) << fmt.err;
  auto again = test::run(iface() + " check " + dir + "/kept.wrl");
  EXPECT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(test::readText(dir + "/kept.wrl").find("KbdSensor"), std::string::npos);
  EXPECT_NE(test::readText(dir + "/kept.wrl").find("Box"), std::string::npos);
}

// Bad legacy input through `iface convert` (lenient, the default): a skipped node whose braces
// never close, unknown nodes nested deeper than the limit, and a 1.0 file with a broken fields
// description each end with FILE:LINE:COL: error: and exit status 1 -- not a signal, not a hang
// (test::run waits; the ctest timeout is the guard). Positions counted by hand.
TEST(BadLegacyCli, ClearErrorsNoCrashNoHang) {
  std::string dir = test::tempDir("legacy_bad");
  struct Case {
    std::string name, text, expect, also;
  };
  std::string deep = "#VRML V2.0 utf8\n";
  for (int i = 0; i < 100000; ++i) deep += "Foo { x ";
  std::vector<Case> cases = {
      {"unclosed.wrl", "#VRML V2.0 utf8\nGroup { children [\n  KbdSensor { keys [ \"a\" \n",
       "unclosed.wrl:3:13: error: '{' of 'KbdSensor' is not closed", ""},
      {"deep.wrl", deep, "deep.wrl:2:", "nesting limit"},
      {"fields1.wrl", "#VRML V1.0 ascii\nSeparator {\n  Glow { fields [ SFFloat ] amount 2 }\n  Sphere { }\n}\n",
       "fields1.wrl:3:27: error: expected a field name after SFFloat", ""},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    test::writeText(dir + "/" + c.name, c.text);
    auto t0 = std::chrono::steady_clock::now();
    auto r = test::run(iface() + " convert " + dir + "/" + c.name + " -o " + dir + "/" + c.name + ".glb");
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 1) << r.err;  // 1: invalid input (a crash would be 128 + the signal)
    EXPECT_THAT(r.err, HasSubstr(c.expect));
    EXPECT_THAT(r.err, HasSubstr(c.also));
    EXPECT_THAT(r.err, HasSubstr(": error: "));
    EXPECT_FALSE(fs::exists(dir + "/" + c.name + ".glb")) << "no output for a refused file";
    EXPECT_LT(seconds, 30.0);  // a guard against a hang, not a speed target
  }
}

// ---------------------------------------------------------------- Inline files through the verbs

// H-Anim 1.1 bodies are Transforms around Inlined segment files. `convert --inline` and `info
// --inline` read them (they used to be read by `check --inline` alone); the expected numbers are
// counted by hand from the two files.
TEST(InlineCli, ConvertAndInfoReadInlineFiles) {
  std::string dir = test::tempDir("legacy_inline");
  fs::create_directories(dir + "/parts");
  test::writeText(dir + "/parts/arm.wrl",
                  "#VRML V2.0 utf8\n"
                  "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 2 0 0, 0 5 0] } coordIndex [0 1 2 -1] } }\n");
  test::writeText(dir + "/body.wrl",
                  "#VRML V2.0 utf8\nDEF l_arm Transform { translation 1 0 0 children Inline { url \"parts/arm.wrl\" } }\n");
  std::string gltf = dir + "/body.gltf";
  auto conv = test::run(iface() + " convert " + dir + "/body.wrl --inline -o " + gltf);
  ASSERT_EQ(conv.status, 0) << conv.err;
  nlohmann::json j = nlohmann::json::parse(test::readText(gltf));
  ASSERT_EQ(j["meshes"].size(), 1u);
  int pos = j["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>();
  const nlohmann::json& acc = j["accessors"][static_cast<std::size_t>(pos)];
  EXPECT_EQ(acc["count"].get<int>(), 3);
  EXPECT_EQ(acc["min"], nlohmann::json::parse("[0, 0, 0]"));
  EXPECT_EQ(acc["max"], nlohmann::json::parse("[2, 5, 0]"));
  // Without --inline: no mesh, and the warning names the option.
  auto plain = test::run(iface() + " convert " + dir + "/body.wrl -o " + dir + "/plain.gltf");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_THAT(plain.err, HasSubstr("--inline"));
  EXPECT_EQ(nlohmann::json::parse(test::readText(dir + "/plain.gltf")).value("meshes", nlohmann::json::array()).size(), 0u);
  // info: the inlined file counted apart: Shape, IndexedFaceSet, Coordinate; 3 points, 1 face.
  auto info = test::run(iface() + " info " + dir + "/body.wrl --inline --json");
  ASSERT_EQ(info.status, 0) << info.err;
  nlohmann::json in = nlohmann::json::parse(info.out)["inlined"];
  EXPECT_EQ(in["files"].get<int>(), 1);
  EXPECT_EQ(in["nodes"].get<int>(), 3);
  EXPECT_EQ(in["coordinate_points"].get<int>(), 3);
  EXPECT_EQ(in["faces"].get<int>(), 1);
}

// ---------------------------------------------------------------- batches

// The tree: 1,000 files, the corpus repeated with a few broken ones. Its files are the
// corpus files whose outcome is known without the converter: those tests/corpus/expectations.tsv
// does not list or lists as `counts` (valid VRML97), the VRML 1.0 ones, and those that use only extension nodes or
// fields (the lenient corpus pass converts them) -- these must convert; the two with an X3D
// header -- these must fail; and files written here that no reader accepts. Up to 200 KB each
// (MANIFEST.tsv's size column), as the benchmark takes them. One converter pass over the tree
// costs about 8 s of CPU on the 2-core build machine (bench/batch_bench.sh); every later run
// here only checks dates.
struct Tree {
  std::string root;
  std::set<std::string> files;   // every input path
  std::set<std::string> broken;  // the inputs that must fail
  std::size_t sources = 0;       // distinct corpus files used
};

Tree makeTree(const std::string& root, std::size_t n, std::size_t broken) {
  Tree t;
  t.root = root;
  std::map<std::string, std::vector<std::string>> expect;  // path -> kind, detail, reason
  std::ifstream e(test::sourceDir() + "/tests/corpus/expectations.tsv");
  for (std::string line; std::getline(e, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, '\t');) c.push_back(f);
    if (!c.empty()) expect[c[0]] = std::vector<std::string>(c.begin() + 1, c.end());
  }
  std::vector<std::pair<std::string, bool>> sources;  // corpus path, must fail
  std::string corpus = test::sharedDir() + "/corpus";
  std::ifstream m(corpus + "/MANIFEST.tsv");
  std::string line;
  std::getline(m, line);
  while (std::getline(m, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, '\t');) c.push_back(f);
    if (c.size() < 2 || std::stol(c[1]) >= 200000) continue;
    auto it = expect.find(c[0]);
    if (it == expect.end()) {
      sources.push_back({c[0], false});
      continue;
    }
    const std::vector<std::string>& x = it->second;
    std::string kind = x.empty() ? "" : x[0], detail = x.size() > 1 ? x[1] : "", reason = x.size() > 2 ? x[2] : "";
    if (kind == "counts") sources.push_back({c[0], false});
    if (kind == "version" && reason.rfind("VRML 1.0", 0) == 0) sources.push_back({c[0], false});
    if (kind == "version" && reason == "X3D header") sources.push_back({c[0], true});
    if ((kind == "extension" || kind == "extfield") && detail.find('~') == std::string::npos)
      sources.push_back({c[0], false});
  }
  t.sources = sources.size();
  if (sources.empty()) return t;
  for (std::size_t i = 0; i + broken < n; ++i) {
    const auto& src = sources[i % sources.size()];
    std::string dir = root + "/d" + std::to_string(i % 10) + "/e" + std::to_string(i % 7);
    fs::create_directories(dir);
    bool gz = src.first.size() > 3 && src.first.compare(src.first.size() - 3, 3, ".gz") == 0;
    std::string link = dir + "/f" + std::to_string(i) + (gz ? ".wrl.gz" : ".wrl");
    fs::create_symlink(corpus + "/" + src.first, link);
    t.files.insert(link);
    if (src.second) t.broken.insert(link);
  }
  for (std::size_t i = 0; i < broken; ++i) {
    std::string p = root + "/broken" + std::to_string(i) + (i % 2 ? ".wrl" : ".wrz");
    test::writeText(p, i % 2 ? "#VRML V2.0 utf8\nGroup { children [ Shape { geometry Box { size 1 2 } " : "not vrml at all");
    t.files.insert(p);
    t.broken.insert(p);
  }
  return t;
}

struct ReportLine {
  std::string input, status;
};

std::vector<ReportLine> readReport(const std::string& path) {
  std::vector<ReportLine> out;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);) {
    auto field = [&](const std::string& k) {
      std::size_t at = line.find("\"" + k + "\": \"");
      if (at == std::string::npos) return std::string();
      at += k.size() + 5;
      return line.substr(at, line.find('"', at) - at);
    };
    out.push_back({field("input"), field("status")});
  }
  return out;
}

std::size_t countParts(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    n += e.path().string().find(".part.glb") != std::string::npos;
  return n;
}

class Batch : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::tempDir("legacy_batch"); }
  std::string dir_;
};

// One tree through everything the issue asks of a batch: a run with -j 2 killed part way, the
// run that resumes it (the report lists every file once; what the killed run finished is kept),
// a second run that converts nothing, and three shards that are disjoint and cover the tree.
TEST_F(Batch, ThousandFileTreeKilledResumedRepeatedSharded) {
  IFACE_REQUIRE_SHARED();
  const std::size_t kFiles = 1000;
  Tree t = makeTree(dir_ + "/in", kFiles, 10);
  ASSERT_EQ(t.files.size(), kFiles);
  EXPECT_GE(t.sources, 300u) << "the corpus is repeated about three times, not one file a thousand times";
  EXPECT_GE(t.broken.size(), 14u);  // the 10 written here and the X3D-header files' copies
  std::string out = dir_ + "/out";
  fs::create_directories(out);

  // Killed: the run in its own process group, stopped hard once part of the tree is done.
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);
    std::string cmd = iface() + " convert " + t.root + " -o " + out + " -j 2 --report " + dir_ + "/killed.jsonl >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (readReport(dir_ + "/killed.jsonl").size() < 50 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(-pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  std::vector<ReportLine> killed = readReport(dir_ + "/killed.jsonl");
  ASSERT_GE(killed.size(), 50u);
  ASSERT_LT(killed.size(), kFiles) << "the run finished before it could be stopped";
  std::set<std::string> done_before;
  for (const ReportLine& l : killed)
    if (l.status == "ok") done_before.insert(l.input);

  // Resumed: every file is in the report once, each with the status its source calls for; what
  // the killed run converted is kept ("skipped"), and nothing half-written is left.
  auto resumed = test::run(iface() + " convert " + t.root + " -o " + out + " -j 2");
  EXPECT_EQ(resumed.status, 1) << "broken files make the exit status 1\n" << resumed.err;
  std::vector<ReportLine> r1 = readReport(out + "/report.jsonl");
  ASSERT_EQ(r1.size(), kFiles);
  std::set<std::string> seen;
  std::size_t skipped = 0, in_flight = 0;
  for (const ReportLine& l : r1) {
    EXPECT_TRUE(seen.insert(l.input).second) << l.input << " is reported twice";
    if (t.broken.count(l.input)) {
      EXPECT_EQ(l.status, "failed") << l.input;
    } else if (done_before.count(l.input)) {
      EXPECT_EQ(l.status, "skipped") << l.input << " was converted by the killed run";
      ++skipped;
    } else if (l.status == "skipped") {
      ++in_flight;  // written by the killed run, which was stopped before it could report it
    } else {
      EXPECT_EQ(l.status, "ok") << l.input;
    }
  }
  EXPECT_EQ(seen, t.files);
  EXPECT_EQ(skipped, done_before.size());
  EXPECT_LE(in_flight, 2u) << "at most one file per worker can be finished but not reported";
  EXPECT_EQ(countParts(out), 0u) << "half-written outputs are replaced";
  // The tree is mirrored: d3/e3/f73.wrl -> d3/e3/f73.glb, a GLB container.
  std::string glb = out + "/d3/e3/f73.glb";
  ASSERT_TRUE(fs::exists(glb));
  EXPECT_EQ(test::readText(glb).substr(0, 4), "glTF");

  // Again: nothing is converted; the broken files fail again.
  auto second = test::run(iface() + " convert " + t.root + " -o " + out + " -j 2");
  EXPECT_EQ(second.status, 1);
  std::vector<ReportLine> r2 = readReport(out + "/report.jsonl");
  ASSERT_EQ(r2.size(), kFiles);
  for (const ReportLine& l : r2) EXPECT_EQ(l.status, t.broken.count(l.input) ? "failed" : "skipped") << l.input;

  // Shards: three slices, disjoint, covering the tree; the same slice again is the same files,
  // also once the tree has grown.
  std::set<std::string> all;
  std::vector<std::set<std::string>> slices(3);
  for (int i = 0; i < 3; ++i) {
    std::string rep = dir_ + "/shard" + std::to_string(i) + ".jsonl";
    test::run(iface() + " convert " + t.root + " -o " + out + " -j 2 --shard " + std::to_string(i) + "/3 --report " + rep);
    for (const ReportLine& l : readReport(rep)) {
      EXPECT_TRUE(all.insert(l.input).second) << l.input << " is in two slices";
      slices[static_cast<std::size_t>(i)].insert(l.input);
    }
    // A slice is a hash modulo 3: about a third each (binomial, 1,000 files: 333 +- 15).
    EXPECT_GT(slices[static_cast<std::size_t>(i)].size(), 250u);
  }
  EXPECT_EQ(all, t.files);
  std::string rep = dir_ + "/again.jsonl";
  test::run(iface() + " convert " + t.root + " -o " + out + " --shard 1/3 --report " + rep);
  std::set<std::string> again;
  for (const ReportLine& l : readReport(rep)) again.insert(l.input);
  EXPECT_EQ(again, slices[1]);
  // Files added to the tree leave the others in their slices.
  for (int i = 0; i < 12; ++i)
    test::writeText(t.root + "/added" + std::to_string(i) + ".wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\n");
  std::string grown = dir_ + "/grown.jsonl";
  test::run(iface() + " convert " + t.root + " -o " + out + " --shard 1/3 --report " + grown);
  std::set<std::string> old_files;
  for (const ReportLine& l : readReport(grown))
    if (t.files.count(l.input)) old_files.insert(l.input);
  EXPECT_EQ(old_files, slices[1]);
  EXPECT_EQ(test::run(iface() + " convert " + t.root + " -o " + out + " --shard 3/3").status, 2);
}

// A tree's textures go into its .glb files: the image's bytes in the GLB's binary chunk are the
// PNG file's own (glTF 2.0 clause 3.7 and the GLB layout of clause 4.4).
// What a killed run leaves beside the outputs (the part file, the child's summary, and the
// temporaries of an atomic write that was stopped between its mkstemp and its rename) is removed
// by the next run, for its own files only: another shard may be writing into the same directory.
TEST_F(Batch, LeftoversOfAKilledRunAreRemovedForTheShardsOwnFiles) {
  fs::create_directories(dir_ + "/in");
  fs::create_directories(dir_ + "/out");
  const int kFiles = 8;
  auto leftovers = [&](int i) {
    std::string n = "f" + std::to_string(i) + ".glb";
    return std::vector<std::string>{n + ".part.glb", n + ".result.json", "." + n + ".part.glb.tmp-a1B2c3",
                                    "." + n + ".result.json.tmp-Zz09xy"};
  };
  for (int i = 0; i < kFiles; ++i) {
    test::writeText(dir_ + "/in/f" + std::to_string(i) + ".wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\n");
    for (const std::string& l : leftovers(i)) test::writeText(dir_ + "/out/" + l, "half");
  }
  // Not working files of this batch: a user's own files that merely look alike.
  const std::vector<std::string> strangers = {".notes.txt.tmp-abcdef", "f0.glb.part.glb.bak", ".f0.glb.part.glb.tmp-toolong"};
  for (const std::string& n : strangers) test::writeText(dir_ + "/out/" + n, "keep");
  auto r = test::run(iface() + " convert " + dir_ + "/in -o " + dir_ + "/out --shard 0/2 --report " + dir_ + "/rep.jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  std::set<std::string> mine;
  for (const ReportLine& l : readReport(dir_ + "/rep.jsonl")) mine.insert(fs::path(l.input).filename().string());
  ASSERT_GT(mine.size(), 0u);
  ASSERT_LT(mine.size(), static_cast<std::size_t>(kFiles)) << "both shards need files for this test";
  for (int i = 0; i < kFiles; ++i) {
    bool ours = mine.count("f" + std::to_string(i) + ".wrl") > 0;
    EXPECT_EQ(fs::exists(dir_ + "/out/f" + std::to_string(i) + ".glb"), ours);
    for (const std::string& l : leftovers(i))
      EXPECT_EQ(fs::exists(dir_ + "/out/" + l), !ours) << l << (ours ? " is left behind" : " belongs to the other shard");
  }
  for (const std::string& n : strangers) EXPECT_TRUE(fs::exists(dir_ + "/out/" + n)) << n << " is not the batch's";
}

TEST_F(Batch, TexturesAreEmbedded) {
  fs::create_directories(dir_ + "/in/heads/ann");
  std::string png = dir_ + "/in/heads/ann/skin.png";
  fs::copy_file(test::sourceDir() + "/docs/studio.png", png);
  test::writeText(dir_ + "/in/heads/ann/face.wrl",
                  "#VRML V2.0 utf8\nShape { appearance Appearance { texture ImageTexture { url \"skin.png\" } } "
                  "geometry Box { } }\n");
  auto r = test::run(iface() + " convert " + dir_ + "/in -o " + dir_ + "/out");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string glb = test::readText(dir_ + "/out/heads/ann/face.glb");
  ASSERT_GE(glb.size(), 28u);
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, glb.data() + at, 4);
    return static_cast<std::size_t>(v);
  };
  std::size_t json_len = u32(12);
  nlohmann::json j = nlohmann::json::parse(glb.substr(20, json_len));
  ASSERT_EQ(j["images"].size(), 1u);
  EXPECT_EQ(j["images"][0]["mimeType"], "image/png");
  const nlohmann::json& view = j["bufferViews"][j["images"][0]["bufferView"].get<std::size_t>()];
  std::size_t bin = 20 + json_len + 8;  // after the JSON chunk and the BIN chunk's header
  std::string bytes = glb.substr(bin + view.value("byteOffset", 0), view["byteLength"].get<std::size_t>());
  EXPECT_TRUE(bytes == test::readText(png)) << "the embedded image is not the PNG file";
}

// Several directories keep their own names as the first folder; every report object carries
// status, sizes, time, warnings and what was dropped (hand-written file, positions by hand); an
// input changed after its output is converted again.
TEST_F(Batch, ReportFieldsSeveralDirectoriesAndChangedInputs) {
  const std::string text = "#VRML V2.0 utf8\nGroup { children [\n  KbdSensor { keys [ \"a\" ] }\n"
                           "  Transform { normalTexture ImageTexture { url \"n.png\" } children Shape { geometry Box { } } }\n] }\n";
  for (const char* d : {"/a", "/b"}) {
    fs::create_directories(dir_ + d);
    test::writeText(dir_ + d + "/f.wrl", text);
  }
  std::string out = dir_ + "/out";
  auto r = test::run(iface() + " convert " + dir_ + "/a " + dir_ + "/b -o " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream rep(out + "/report.jsonl");
  std::set<std::string> outputs;
  for (std::string line; std::getline(rep, line);) {
    nlohmann::json j = nlohmann::json::parse(line);
    SCOPED_TRACE(line);
    outputs.insert(j["output"].get<std::string>());
    EXPECT_EQ(j["status"], "ok");
    EXPECT_EQ(j["input_bytes"].get<std::size_t>(), text.size());
    EXPECT_EQ(j["output_bytes"].get<std::size_t>(), fs::file_size(j["output"].get<std::string>()));
    EXPECT_GE(j["seconds"].get<double>(), 0.0);
    EXPECT_EQ(j["result"]["warnings"].get<int>(), 2);
    const nlohmann::json& dropped = j["result"]["dropped"];
    ASSERT_EQ(dropped.size(), 2u);
    EXPECT_EQ(dropped[0]["kind"], "node");
    EXPECT_EQ(dropped[0]["name"], "KbdSensor");
    EXPECT_EQ(dropped[0]["line"].get<int>(), 3);
    EXPECT_EQ(dropped[0]["col"].get<int>(), 3);
    EXPECT_EQ(dropped[0]["extension"], "a Cortona extension");
    EXPECT_EQ(dropped[1]["kind"], "field");
    EXPECT_EQ(dropped[1]["line"].get<int>(), 4);
    EXPECT_EQ(dropped[1]["col"].get<int>(), 15);
  }
  EXPECT_EQ(outputs, (std::set<std::string>{out + "/a/f.glb", out + "/b/f.glb"}));
  // b/f.wrl changes after its output was written (its time set a minute ahead): only it is
  // converted again.
  fs::last_write_time(dir_ + "/b/f.wrl", fs::last_write_time(out + "/b/f.glb") + std::chrono::minutes(1));
  test::run(iface() + " convert " + dir_ + "/a " + dir_ + "/b -o " + out);
  std::map<std::string, std::string> status;
  for (const ReportLine& l : readReport(out + "/report.jsonl")) status[l.input] = l.status;
  EXPECT_EQ(status[dir_ + "/a/f.wrl"], "skipped");
  EXPECT_EQ(status[dir_ + "/b/f.wrl"], "ok");
}

// Progress with an ETA on a terminal only: the same batch under a pseudo-terminal (util-linux
// `script`, part of every Debian system) and with stderr captured.
TEST_F(Batch, ProgressWithEtaOnATerminalOnly) {
  if (test::run("command -v script").status != 0) GTEST_SKIP() << "util-linux 'script' is not installed";
  fs::create_directories(dir_ + "/in");
  for (int i = 0; i < 40; ++i)
    test::writeText(dir_ + "/in/f" + std::to_string(i) + ".wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\n");
  auto tty = test::run("script -qec '" + iface() + " convert " + dir_ + "/in -o " + dir_ + "/tty -j 2' /dev/null");
  EXPECT_EQ(tty.status, 0) << tty.out;
  EXPECT_THAT(tty.out, HasSubstr("iface convert: files 40/40 (0 failed, ETA 0 s)"));
  auto plain = test::run(iface() + " convert " + dir_ + "/in -o " + dir_ + "/plain -j 2");
  EXPECT_EQ(plain.status, 0) << plain.err;
  EXPECT_THAT(plain.err, ::testing::Not(HasSubstr("ETA")));
  EXPECT_THAT(plain.err, HasSubstr("40 files"));
  EXPECT_THAT(plain.err, HasSubstr("(40 converted, 0 up to date, 0 failed)"));
}

}  // namespace
}  // namespace iface
