// The real FaceGen head (../shared/faces/facegen/Jane.tri, 100 morphs) through the whole rig
// pipeline as a user runs it: import-tri -> extract -> pose each morph at weight 1, which must
// reproduce the morph within 1e-5 of the head's bounding-box diagonal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "iface/base/file_io.h"
#include "iface/rig/keys.h"
#include "iface/rig/rig.h"
#include "parsers/tri/tri.h"
#include "parsers/vrml97/parser.h"
#include "support/test_support.h"

namespace iface {
namespace {

class FaceGen : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::sharedDir().empty()) return;
    tri_ = test::sharedDir() + "/faces/facegen/Jane.tri";
  }
  std::string tri_;
};

TEST_F(FaceGen, TriFileFacts) {
  IFACE_REQUIRE_SHARED();
  Result<std::string> bytes = readFile(tri_);
  ASSERT_TRUE(bytes.ok());
  DiagnosticSink sink;
  auto head = parseTri(*bytes, tri_, sink);
  ASSERT_NE(head, nullptr) << sink.formatAll();
  // The facts of ../shared/faces/facegen/SOURCE.txt: 5850 vertices, 5790 quads, 6188 UVs,
  // 88 difference and 12 stat morphs.
  EXPECT_EQ(head->vertices.size(), 5850u);
  EXPECT_EQ(head->quads.size(), 5790u);
  EXPECT_EQ(head->triangles.size(), 0u);
  EXPECT_EQ(head->uvs.size(), 6188u);
  EXPECT_EQ(head->difference_morphs, 88u);
  EXPECT_EQ(head->morphs.size(), 100u);
  EXPECT_TRUE(sink.diagnostics().empty()) << sink.formatAll();
  // Every truncation of the file is an error, not a crash.
  for (std::size_t cut : {std::size_t{0}, std::size_t{7}, std::size_t{60}, std::size_t{1000}, bytes->size() / 2,
                          bytes->size() - 1}) {
    DiagnosticSink s;
    EXPECT_EQ(parseTri(std::string_view(*bytes).substr(0, cut), tri_, s), nullptr) << cut;
    EXPECT_TRUE(s.hasErrors());
  }
}

TEST_F(FaceGen, ImportExtractPoseReproducesEveryMorph) {
  IFACE_REQUIRE_SHARED();
  std::string dir = test::tempDir("facegen");
  std::string iface = test::ifaceBinary();
  auto imp = test::run(iface + " import-tri " + tri_ + " -o " + dir + "/jane");
  ASSERT_EQ(imp.status, 0) << imp.err;
  auto ext = test::run(iface + " extract --dir " + dir + "/jane -o " + dir + "/jane.rig");
  ASSERT_EQ(ext.status, 0) << ext.err;

  Result<std::string> bytes = readFile(tri_);
  DiagnosticSink sink;
  auto head = parseTri(*bytes, tri_, sink);
  ASSERT_NE(head, nullptr);
  auto rig = FaceRig::load(dir + "/jane.rig", sink);
  ASSERT_NE(rig, nullptr) << sink.formatAll();
  ASSERT_EQ(rig->expressionNames().size(), 100u);
  Vec3 lo = head->vertices[0], hi = lo;
  for (const Vec3& p : head->vertices)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  const double limit = 1e-5 * length(hi - lo);
  std::size_t checked_cli = 0;
  for (std::size_t m = 0; m < head->morphs.size(); ++m) {
    // The morph straight from the TRI data.
    std::vector<Vec3> expected = head->vertices;
    for (std::size_t k = 0; k < head->morphs[m].indices.size(); ++k)
      expected[head->morphs[m].indices[k]] = head->morphs[m].positions[k];
    std::vector<float> w(100, 0.0f);
    w[m] = 1;
    PosedRig posed;
    rig->pose(w, posed);
    ASSERT_EQ(posed.points.size(), 1u);
    double worst = 0;
    for (std::size_t v = 0; v < expected.size(); ++v) worst = std::max<double>(worst, length(posed.points[0][v] - expected[v]));
    EXPECT_LE(worst, limit) << rig->expressionNames()[m];
    // Every 10th morph also through `iface pose`, read back as VRML.
    if (m % 10 == 0) {
      std::string out = dir + "/pose.wrl";
      auto pose = test::run(iface + " pose " + dir + "/jane.rig --set " + rig->expressionNames()[m] + "=1 -o " + out);
      ASSERT_EQ(pose.status, 0) << pose.err;
      DiagnosticSink ps;
      auto scene = parseVrmlFile(out, ParseOptions{}, ps);
      ASSERT_FALSE(ps.hasErrors()) << ps.formatAll();
      NodeKeys keys = computeNodeKeys(*scene);
      const auto& pts = keys.by_key.at("HeadCoord")->value("point").floats();
      ASSERT_EQ(pts.size(), expected.size() * 3);
      double w2 = 0;
      for (std::size_t v = 0; v < expected.size(); ++v)
        w2 = std::max<double>(w2, length(Vec3(pts[3 * v], pts[3 * v + 1], pts[3 * v + 2]) - expected[v]));
      EXPECT_LE(w2, limit) << rig->expressionNames()[m];
      ++checked_cli;
    }
  }
  EXPECT_EQ(checked_cli, 10u);
  // All weights zero: the canonical head.
  PosedRig zero;
  rig->pose(std::vector<float>(100, 0.0f), zero);
  EXPECT_EQ(zero.points[0], head->vertices);
}

}  // namespace
}  // namespace iface
