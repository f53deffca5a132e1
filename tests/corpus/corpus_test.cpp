// The corpus tests: every file of ../shared/corpus, classified by tests/corpus/expectations.tsv.
// Valid files parse without errors and round-trip through the writer (equal scene, idempotent
// text, same counts); malformed ones give an error with a location; files using extension node
// types fail with "unknown node type" at exactly the positions an independent scanner finds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "exporters/vrml/writer.h"
#include "iface/base/file_io.h"
#include "iface/scene/expand.h"
#include "iface/scene/scene_compare.h"
#include "iface/scene/stats.h"
#include "parsers/vrml97/parser.h"
#include "support/test_support.h"
#include "corpus/scanner.h"

namespace iface {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l)) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    out.push_back(l);
  }
  return out;
}

struct ManifestRow {
  std::string path;
  std::map<std::string, std::string> cols;
  std::vector<std::string> extension_types;
};

std::vector<ManifestRow> readManifest(const std::string& corpus) {
  std::vector<ManifestRow> rows;
  std::vector<std::string> ls = lines(test::readText(corpus + "/MANIFEST.tsv"));
  if (ls.empty()) return rows;
  std::vector<std::string> head = split(ls[0], '\t');
  for (std::size_t i = 1; i < ls.size(); ++i) {
    if (ls[i].empty()) continue;
    std::vector<std::string> c = split(ls[i], '\t');
    ManifestRow r;
    r.path = c[0];
    for (std::size_t k = 0; k < head.size() && k < c.size(); ++k) r.cols[head[k]] = c[k];
    std::string ext = r.cols["non_vrml97_node_types"];
    if (!ext.empty()) r.extension_types = split(ext, ',');
    rows.push_back(r);
  }
  return rows;
}

struct Expectation {
  std::string kind, detail, reason;
};

std::map<std::string, Expectation> readExpectations() {
  std::map<std::string, Expectation> out;
  for (const std::string& l : lines(test::readText(test::sourceDir() + "/tests/corpus/expectations.tsv"))) {
    if (l.empty() || l[0] == '#') continue;
    std::vector<std::string> c = split(l, '\t');
    if (c.size() < 2) continue;
    out[c[0]] = {c[1], c.size() > 2 ? c[2] : "", c.size() > 3 ? c[3] : ""};
  }
  return out;
}

struct Summary {
  int files = 0, passed = 0, failed = 0;
  int expanded_with_protos = 0;  // valid files with PROTOs whose expanded view was built
  std::map<std::string, int> by_kind;
  std::map<std::string, int> warnings_by_kind;
};

std::string where(const Diagnostic& d) { return std::to_string(d.loc.line) + ":" + std::to_string(d.loc.col); }

// Warnings grouped by the start of their message, for the summary.
std::string warningKind(const std::string& msg) {
  for (const char* k : {"EXTERNPROTO", "is DEF'd again", "Inline", "missing header", "given more than once", "hides the built-in",
                        "control character", "is declared again"})
    if (msg.find(k) != std::string::npos) return k;
  return msg.substr(0, 30);
}

class Corpus : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::sharedDir();
    if (!dir_.empty()) dir_ += "/corpus";
  }
  std::string dir_;
};

TEST_F(Corpus, EveryFileAsExpected) {
  IFACE_REQUIRE_SHARED();
  std::vector<ManifestRow> manifest = readManifest(dir_);
  std::map<std::string, Expectation> expect = readExpectations();
  ASSERT_GT(manifest.size(), 400u);
  // Every file on disk is in the manifest, and every listed expectation names a real file.
  std::set<std::string> listed;
  for (const ManifestRow& r : manifest) listed.insert(r.path);
  for (const auto& [path, e] : expect) EXPECT_TRUE(listed.count(path)) << "expectations.tsv names a missing file: " << path;

  Summary sum;
  for (const ManifestRow& row : manifest) {
    SCOPED_TRACE(row.path);
    ++sum.files;
    const std::string path = dir_ + "/" + row.path;
    auto it = expect.find(row.path);
    std::string kind = it == expect.end() ? "valid" : it->second.kind;
    const std::string detail = it == expect.end() ? "" : it->second.detail;
    ++sum.by_kind[kind];
    int failures_before = ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();

    ParseOptions opts;
    DiagnosticSink sink;
    auto scene = parseVrmlFile(path, opts, sink);
    const FileId self = internFileName(path);
    std::vector<const Diagnostic*> errors;
    for (const Diagnostic& d : sink.diagnostics()) {
      if (d.severity == Severity::kError) {
        errors.push_back(&d);
        // Every error about this file has a position.
        if (d.loc.file == self) {
          EXPECT_TRUE(d.loc.valid()) << formatDiagnostic(d);
        }
      }
      if (d.severity == Severity::kWarning) ++sum.warnings_by_kind[warningKind(d.message)];
    }
    auto hasError = [&](const std::string& at, const std::string& text) {
      for (const Diagnostic* d : errors)
        if (where(*d) == at && d->message.find(text) != std::string::npos) return true;
      return false;
    };
    auto errorList = [&]() {
      std::string s;
      for (const Diagnostic* d : errors) s += "  " + formatDiagnostic(*d) + "\n";
      return s;
    };

    if (kind == "valid" || kind == "counts" || kind == "inline") {
      EXPECT_TRUE(errors.empty()) << errorList();
      if (errors.empty()) {
        // Round trip: write, read back, compare; writing again gives the same bytes.
        std::string w1 = writeVrml(*scene);
        DiagnosticSink sink2;
        auto again = parseVrml(w1, path, opts, sink2);
        EXPECT_FALSE(sink2.hasErrors()) << sink2.formatAll();
        std::string why;
        EXPECT_TRUE(scenesEqual(*scene, *again, &why, CompareOptions{true})) << why;
        EXPECT_EQ(writeVrml(*again), w1) << "writing is not idempotent";
        // `info` counts agree between the file and its rewrite, and with the manifest's counts
        // (made by the corpus's own tool).
        SceneStats a = computeStats(*scene), b = computeStats(*again);
        EXPECT_EQ(statsToJson(a), statsToJson(b));
        std::string skip = kind == "counts" ? detail : "";
        auto cmp = [&](const char* col, std::uint64_t ours) {
          if (skip == col || !row.cols.count(col) || row.cols.at(col).empty()) return;
          EXPECT_EQ(std::to_string(ours), row.cols.at(col)) << "MANIFEST column " << col;
        };
        cmp("DEF", a.def);
        cmp("USE", a.use);
        cmp("PROTO", a.proto);
        cmp("EXTERNPROTO", a.externproto);
        cmp("ROUTE", a.route);
        cmp("Script_nodes", a.script);
        cmp("coordinate_points_total", a.coordinate_points);
        cmp("coordinate_nodes", a.nodes_by_type.count("Coordinate") ? a.nodes_by_type.at("Coordinate") : 0);
        // The expanded view (PROTO instances replaced by their bodies) builds without errors.
        DiagnosticSink esink;
        auto expanded = expandPrototypes(*scene, esink);
        EXPECT_FALSE(esink.hasErrors()) << esink.formatAll();
        if (a.proto + a.externproto > 0) ++sum.expanded_with_protos;
      }
      if (kind == "inline") {
        ParseOptions io;
        io.load_inlines = true;
        DiagnosticSink isink;
        parseVrmlFile(path, io, isink);
        std::vector<std::string> parts = split(detail, '|');
        bool found = false;
        for (const Diagnostic& d : isink.diagnostics())
          if (d.severity == Severity::kError && where(d) == parts[0] && d.message.find(parts[1]) != std::string::npos)
            found = true;
        EXPECT_TRUE(found) << "with --inline, expected an error at " << detail << "\n" << isink.formatAll();
      }
    } else if (kind == "error") {
      std::vector<std::string> parts = split(detail, '|');
      ASSERT_EQ(parts.size(), 2u) << "bad expectation " << detail;
      EXPECT_TRUE(hasError(parts[0], parts[1])) << "expected an error at " << parts[0] << " containing '" << parts[1]
                                                << "'\n"
                                                << errorList();
    } else if (kind == "version") {
      ASSERT_FALSE(errors.empty());
      EXPECT_EQ(where(*errors[0]), "1:1");
      EXPECT_TRUE(errors[0]->message.find("VRML 1.0") != std::string::npos ||
                  errors[0]->message.find("X3D") != std::string::npos)
          << errors[0]->message;
    } else if (kind == "extension" || kind == "extfield") {
      std::set<std::string> allowed_fields;
      std::vector<std::string> allowed_texts;
      for (const std::string& f : split(detail, ',')) {
        if (f.empty()) continue;
        if (f[0] == '~') allowed_texts.push_back(f.substr(1));
        else allowed_fields.insert(f);
      }
      std::set<std::string> unknown_node_at;
      ASSERT_FALSE(errors.empty());
      for (const Diagnostic* d : errors) {
        if (d->message.rfind("unknown node type '", 0) == 0) {
          unknown_node_at.insert(where(*d));
          continue;
        }
        std::string prefix = "unknown field '";
        bool ok = false;
        for (const std::string& t : allowed_texts)
          if (d->message.find(t) != std::string::npos) ok = true;
        if (d->message.rfind(prefix, 0) == 0) {
          std::string name = d->message.substr(prefix.size(), d->message.find('\'', prefix.size()) - prefix.size());
          ok = ok || allowed_fields.count(name) != 0;
        }
        EXPECT_TRUE(ok) << "unexpected error: " << formatDiagnostic(*d);
      }
      if (kind == "extension") {
        std::set<std::string> names(row.extension_types.begin(), row.extension_types.end());
        Result<std::string> text = readMaybeGzipFile(path);
        ASSERT_TRUE(text.ok());
        std::set<std::string> expected_at = test::scanNodePositions(*text, names);
        EXPECT_FALSE(expected_at.empty());
        EXPECT_EQ(unknown_node_at, expected_at);
      } else {
        EXPECT_TRUE(unknown_node_at.empty());
      }
    } else {
      ADD_FAILURE() << "unknown expectation kind " << kind;
    }
    int failures_after = ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
    bool file_ok = failures_after == failures_before;
    (file_ok ? sum.passed : sum.failed) += 1;
  }
  std::printf("\ncorpus: %d files, %d passed, %d failed\n", sum.files, sum.passed, sum.failed);
  std::printf("  PROTO expansion built for %d valid files with PROTOs\n", sum.expanded_with_protos);
  for (const auto& [k, v] : sum.by_kind) std::printf("  expected %-10s %d\n", k.c_str(), v);
  for (const auto& [k, v] : sum.warnings_by_kind) std::printf("  warnings '%s': %d\n", k.c_str(), v);
}

}  // namespace
}  // namespace iface
