// The corpus's lenient pass: every file of ../shared/corpus that `iface check` rejects only for
// extension node types or extension fields (tests/corpus/expectations.tsv kinds `extension` and
// `extfield` with no other error allowed) converts to a glb that the Khronos validator passes,
// with one "unknown node type" warning per dropped node at exactly the positions the corpus
// test's own scanner finds (tests/corpus/scanner.h), and no other skipped thing than the listed
// extension fields.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "corpus/scanner.h"
#include "support/test_support.h"

namespace iface {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string f; std::getline(ss, f, sep);) out.push_back(f);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

TEST(LenientCorpus, ExtensionFilesConvertWithAWarningPerDroppedNode) {
  IFACE_REQUIRE_SHARED();
  std::string tools = test::sourceDir() + "/tools/node";
  if (!fs::exists(tools + "/node_modules/gltf-validator")) FAIL() << "the npm tools are missing: run scripts/setup";
  const std::string corpus = test::sharedDir() + "/corpus";
  std::map<std::string, std::string> ext_types;  // path -> MANIFEST's non-VRML97 node types
  {
    std::ifstream m(corpus + "/MANIFEST.tsv");
    std::string line;
    std::getline(m, line);
    while (std::getline(m, line)) {
      std::vector<std::string> c = split(line, '\t');
      if (c.size() >= 14) ext_types[c[0]] = c[13];
    }
  }
  std::string out = test::tempDir("lenient_corpus");
  std::vector<std::string> glbs;
  int files = 0, dropped_nodes = 0;
  std::ifstream ex(test::sourceDir() + "/tests/corpus/expectations.tsv");
  for (std::string line; std::getline(ex, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> c = split(line, '\t');
    if (c.size() < 3 || (c[1] != "extension" && c[1] != "extfield")) continue;
    if (c[2].find('~') != std::string::npos) continue;  // other errors too: not "only extensions"
    const std::string& rel = c[0];
    SCOPED_TRACE(rel);
    std::set<std::string> allowed_fields;
    for (const std::string& f : split(c[2], ','))
      if (!f.empty()) allowed_fields.insert(f);
    const std::string path = corpus + "/" + rel;
    const std::string glb = out + "/" + std::to_string(files++) + ".glb";
    auto r = test::run(test::ifaceBinary() + " convert '" + path + "' -o " + glb);
    ASSERT_EQ(r.status, 0) << r.err;
    glbs.push_back(glb);
    // The warnings about this file: where nodes were dropped, which fields.
    std::set<std::string> node_at;
    std::stringstream es(r.err);
    for (std::string w; std::getline(es, w);) {
      if (w.rfind(path + ":", 0) != 0) continue;
      std::string rest = w.substr(path.size() + 1);
      std::size_t c1 = rest.find(':'), c2 = rest.find(':', c1 + 1);
      std::string at = rest.substr(0, c2);
      std::string msg = rest.substr(c2 + 2);
      if (msg.rfind("warning: unknown node type '", 0) == 0) {
        EXPECT_NE(msg.find("skipped with its body"), std::string::npos) << w;
        node_at.insert(at);
      } else if (msg.rfind("warning: unknown field '", 0) == 0) {
        std::string name = msg.substr(24, msg.find('\'', 24) - 24);
        EXPECT_TRUE(allowed_fields.count(name)) << "a field that is not an extension was skipped: " << w;
      }
      EXPECT_EQ(msg.find("error:"), std::string::npos) << w;
    }
    if (c[1] == "extension") {
      std::set<std::string> names;
      for (const std::string& t : split(ext_types[rel], ',')) names.insert(t);
      std::set<std::string> expected = test::scanNodePositions(test::readText(path), names);
      EXPECT_FALSE(expected.empty());
      EXPECT_EQ(node_at, expected);
      dropped_nodes += static_cast<int>(node_at.size());
    } else {
      EXPECT_TRUE(node_at.empty());
    }
    EXPECT_NE(r.err.find("iface convert: skipped: "), std::string::npos) << "the report counts what was dropped";
  }
  EXPECT_GE(files, 30);
  // The Khronos validator on every output.
  std::string cmd = "node " + tools + "/validate.mjs";
  for (const std::string& g : glbs) cmd += " '" + g + "'";
  auto v = test::run(cmd);
  int reports = 0;
  std::stringstream vs(v.out);
  for (std::string l; std::getline(vs, l);) {
    if (l.empty()) continue;
    ++reports;
    nlohmann::json j = nlohmann::json::parse(l);
    EXPECT_EQ(j["errors"], 0) << l;
  }
  EXPECT_EQ(reports, files);
  std::printf("\nlenient corpus pass: %d files converted, %d extension nodes dropped at their positions\n", files,
              dropped_nodes);
}

}  // namespace
}  // namespace iface
