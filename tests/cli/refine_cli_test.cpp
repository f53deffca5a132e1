// `iface refine` on the sample head as users run it: refined counts predicted from each mesh's V, E
// and F, every expression's offsets against its face and the canonical face subdivided
// independently, and the refined rig rendered (still smiling) and baked; --help and errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <set>

#include "iface/geom/mesh.h"
#include "iface/geom/subdivide.h"
#include "iface/render/image.h"
#include "iface/rig/keys.h"
#include "iface/rig/rig.h"
#include "iface/scene/field_values.h"
#include "support/test_support.h"

namespace iface {
namespace {

std::string q(const std::string& s) { return "'" + s + "'"; }
std::string iface() { return q(test::ifaceBinary()); }

class RefineCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::tempDir("refine-cli-" + std::to_string(::getpid())));
    auto r = test::run(iface() + " extract --dir " + q(test::binaryDir() + "/samples/head") + " -o " + q(*dir_ + "/head.rig"));
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static std::string* dir_;
};
std::string* RefineCli::dir_ = nullptr;

struct MeshFaces {
  std::vector<std::int32_t> corners;
  std::vector<std::uint32_t> start{0};
};

// The faces of the IndexedFaceSet whose Coordinate has this key, in the rig's canonical scene.
bool facesOf(const FaceRig& rig, const std::string& coord_key, MeshFaces& out) {
  NodeKeys keys = computeNodeKeys(rig.canonicalScene());
  for (const auto& [key, n] : keys.ordered) {
    if (n->type->name != "IndexedFaceSet" || !n->child("coord") || keys.key_of.at(n->child("coord")) != coord_key) continue;
    for (const auto& f : splitFaces(n->value("coordIndex").ints())) {
      out.corners.insert(out.corners.end(), f.begin(), f.end());
      out.start.push_back(static_cast<std::uint32_t>(out.corners.size()));
    }
    return true;
  }
  return false;
}

TEST_F(RefineCli, SampleHeadCountsAndExpressions) {
  const std::string rig1 = *dir_ + "/loop.rig";
  auto r = test::run(iface() + " refine " + q(*dir_ + "/head.rig") + " --subdivide 1 -o " + q(rig1));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("(0 kept)"));  // the sample head is manifold throughout
  DiagnosticSink sink;
  auto before = FaceRig::load(*dir_ + "/head.rig", sink);
  auto after = FaceRig::load(rig1, sink);
  ASSERT_TRUE(before && after) << sink.formatAll();
  ASSERT_EQ(after->expressionNames(), before->expressionNames());
  std::size_t checked = 0;
  for (std::size_t m = 0; m < before->meshes().size(); ++m) {
    const RigMesh& mesh = before->meshes()[m];
    MeshFaces faces;
    if (mesh.is_normal || !facesOf(*before, mesh.key, faces)) continue;
    // Loop after triangulation: V + E points, E counted here from the triangles of a fan.
    std::set<std::pair<std::int32_t, std::int32_t>> edges;
    for (std::size_t f = 0; f + 1 < faces.start.size(); ++f) {
      const std::int32_t* c = faces.corners.data() + faces.start[f];
      const std::size_t n = faces.start[f + 1] - faces.start[f];
      for (std::size_t k = 0; k < n; ++k) edges.insert(std::minmax(c[k], c[(k + 1) % n]));
      for (std::size_t k = 2; k + 1 < n; ++k) edges.insert(std::minmax(c[0], c[k]));  // fan diagonals
    }
    int am = -1;
    for (std::size_t k = 0; k < after->meshes().size(); ++k)
      if (after->meshes()[k].key == mesh.key) am = static_cast<int>(k);
    ASSERT_GE(am, 0) << mesh.key;
    const RigMesh& refined = after->meshes()[static_cast<std::size_t>(am)];
    EXPECT_EQ(refined.points.size(), mesh.points.size() + edges.size()) << mesh.key;

    // Each expression: its face and the canonical face subdivided here, independently.
    auto subdivide = [&](const std::vector<Vec3>& pts) {
      Subdivision s;
      Result<void> built = s.build(faces.corners, faces.start, pts, true, SubdivisionScheme::kLoop, 1);
      EXPECT_TRUE(built.ok()) << built.error();
      return s.apply(pts);
    };
    const std::vector<Vec3> canon = subdivide(mesh.points);
    ASSERT_EQ(canon.size(), refined.points.size());
    for (std::size_t v = 0; v < canon.size(); ++v) ASSERT_LT(length(canon[v] - refined.points[v]), 1e-5f) << mesh.key;
    const float tol = static_cast<float>(before->tolerance()) * refined.diagonal + 2e-6f;
    for (std::size_t e = 0; e < before->expressions().size(); ++e) {
      std::vector<Vec3> pe = mesh.points, pr = refined.points;
      bool moves = false;
      for (const MeshDelta& d : before->expressions()[e].meshes)
        if (d.mesh == m) {
          moves = true;
          for (std::size_t k = 0; k < d.indices.size(); ++k) pe[d.indices[k]] += d.offsets[k];
        }
      for (const MeshDelta& d : after->expressions()[e].meshes)
        if (d.mesh == static_cast<std::uint32_t>(am))
          for (std::size_t k = 0; k < d.indices.size(); ++k) pr[d.indices[k]] += d.offsets[k];
      if (!moves) continue;
      const std::vector<Vec3> alone = subdivide(pe);
      float worst = 0;
      for (std::size_t v = 0; v < alone.size(); ++v) worst = std::max(worst, length(alone[v] - pr[v]));
      EXPECT_LT(worst, tol) << mesh.key << " " << before->expressionNames()[e];
      ++checked;
    }
    // Rigid changes (the head turns) carry through unchanged.
    for (std::size_t e = 0; e < before->expressions().size(); ++e) {
      const auto& a = before->expressions()[e].rigid;
      const auto& b = after->expressions()[e].rigid;
      ASSERT_EQ(a.size(), b.size()) << before->expressionNames()[e];
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_NEAR(a[k].angle, b[k].angle, 1e-6f);
        EXPECT_LT(length(a[k].axis - b[k].axis), 1e-5f);
        EXPECT_LT(length(a[k].translation - b[k].translation), 1e-6f);
      }
    }
  }
  EXPECT_GT(checked, 10u);
}

TEST_F(RefineCli, RefinedHeadRendersSmilingAndBakes) {
  const std::string rig2 = *dir_ + "/cc.rig";
  auto r = test::run(iface() + " refine " + q(*dir_ + "/head.rig") + " --subdivide 1 --scheme catmull-clark -o " + q(rig2));
  ASSERT_EQ(r.status, 0) << r.err;
  // The refined face renders, and smiling changes the picture.
  const std::string still = *dir_ + "/still.png", smile = *dir_ + "/smile.png";
  ASSERT_EQ(test::run(iface() + " render " + q(rig2) + " -o " + q(still) + " --size 96x96").status, 0);
  auto s = test::run(iface() + " render " + q(rig2) + " --set smile_left=1 --set smile_right=1 -o " + q(smile) + " --size 96x96");
  ASSERT_EQ(s.status, 0) << s.err;
  auto a = loadImageFile(still), b = loadImageFile(smile);
  ASSERT_TRUE(a.ok() && b.ok());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a->image.rgba.size(); ++i) differ += a->image.rgba[i] != b->image.rgba[i];
  EXPECT_GT(differ, 20u);
  // And it bakes: the sample animation to glTF.
  const std::string src = test::sourceDir() + "/samples/anim";
  const std::string glb = *dir_ + "/cc.glb";
  auto k = test::run(iface() + " bake " + q(rig2) + " --actions " + q(src + "/head.act") + " --actions " + q(src + "/lips.act") +
                     " --actions " + q(src + "/eyes.act") + " --actions " + q(src + "/emotions.act") + " --actions " +
                     q(src + "/nonintentional.act") + " --actions " + q(src + "/sneeze.act") + " --expressions " +
                     q(src + "/expressions.set") + " --script " + q(src + "/demo.script") + " --fps 15 --duration 2 -o " + q(glb));
  ASSERT_EQ(k.status, 0) << k.err;
  EXPECT_GT(test::readText(glb).size(), 1000u);
}

TEST(RefineCliUsage, HelpAndErrors) {
  auto h = test::run(iface() + " refine --help");
  EXPECT_EQ(h.status, 0);
  EXPECT_THAT(h.out, ::testing::HasSubstr("usage: iface refine RIG --subdivide N -o RIG2"));
  auto zero = test::run(iface() + " refine x.rig --subdivide 0 -o y.rig");
  EXPECT_EQ(zero.status, 2);
  EXPECT_THAT(zero.err, ::testing::HasSubstr("--subdivide needs a whole number from 1 to 4"));
  auto scheme = test::run(iface() + " refine x.rig --subdivide 1 --scheme butterfly -o y.rig");
  EXPECT_EQ(scheme.status, 2);
  EXPECT_THAT(scheme.err, ::testing::HasSubstr("--scheme must be loop or catmull-clark, not 'butterfly'"));
  EXPECT_EQ(test::run(iface() + " refine x.rig -o y.rig").status, 2);
  auto missing = test::run(iface() + " refine /nonexistent/x.rig --subdivide 1 -o y.rig");
  EXPECT_EQ(missing.status, 1);
  EXPECT_THAT(missing.err, ::testing::HasSubstr("/nonexistent/x.rig"));
}

}  // namespace
}  // namespace iface
