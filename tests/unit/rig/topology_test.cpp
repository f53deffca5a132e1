// The topology checks of extraction (docs/rig.md): non-manifold edges, flipped faces and holes
// of meshes made by hand, reported with the mesh's key and the faces' numbers and positions.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "iface/rig/rig.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

TEST(TopologyChecks, ExtractNamesTheMeshAndTheFaces) {
  // Three meshes: a fin (three triangles on the edge 0-1), a closed tetrahedron with face 2
  // reversed, and a box without its top (faces counter-clockwise from outside).
  auto text = [](const std::string& solid) {
    return "#VRML V2.0 utf8\n"
           "Shape { geometry DEF Fin IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0, 0 -1 0, 0 0 1 ] }"
           " coordIndex [ 0 1 2 -1 1 0 3 -1 0 1 4 -1 ] } }\n"
           "Shape { geometry DEF Flip IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0, 0 0 1 ] }"
           " coordIndex [ 0 2 1 -1 0 1 3 -1 3 2 1 -1 0 3 2 -1 ] } }\n"
           "Shape { geometry DEF Box IndexedFaceSet { solid " + solid +
           " coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0 0 1, 1 0 1, 1 1 1, 0 1 1 ] }"
           " coordIndex [ 0 3 2 1 -1 0 1 5 4 -1 2 3 7 6 -1 1 2 6 5 -1 0 4 7 3 -1 ] } }\n";
  };
  for (std::string solid : {"TRUE", "FALSE"}) {
    auto canon = test::parse(text(solid), {}, "box.wrl");
    auto expr = test::parse(text(solid), {}, "same.wrl");
    DiagnosticSink sink;
    auto rig = FaceRig::extract(*canon.scene, {"same"}, {expr.scene.get()}, ExtractOptions{}, sink);
    ASSERT_TRUE(rig);
    std::string all = sink.formatAll();
    // Faces are numbered from 0 in coordIndex order, with where each starts in coordIndex; the
    // place is the IndexedFaceSet's (line 2, column 26).
    EXPECT_THAT(all, ::testing::HasSubstr("box.wrl:2:26: warning: IndexedFaceSet 'Fin': 1 edge(s) shared by more than two "
                                          "faces (non-manifold; the first joins points 0 and 1): faces 0 (coordIndex[0]), "
                                          "1 (coordIndex[4]), 2 (coordIndex[8])"));
    EXPECT_THAT(all, ::testing::HasSubstr("box.wrl:3:27: warning: IndexedFaceSet 'Flip': face(s) 2 (coordIndex[8]) wound "
                                          "against their neighbours"));
    EXPECT_EQ(all.find("'Flip': 1 hole"), std::string::npos);  // the tetrahedron is closed
    // The box's open top: one loop of 4 edges along the four sides, a warning either way (with
    // solid TRUE saying what viewers do).
    const std::string hole = "box.wrl:4:26: warning: IndexedFaceSet 'Box': 1 hole(s) (boundary loops of 4 edges, as missing "
                             "faces leave) along faces 1 (coordIndex[5]), 2 (coordIndex[10]), 3 (coordIndex[15]), 4 "
                             "(coordIndex[20])";
    EXPECT_THAT(all, ::testing::HasSubstr(solid == "TRUE" ? hole + "; with solid TRUE viewers may cull" : hole + "\n"));
    // The fin's borders are the whole outline of a three-face patch, not holes.
    EXPECT_EQ(all.find("'Fin': 2 hole"), std::string::npos);
    ExtractOptions quiet;
    quiet.check_topology = false;
    DiagnosticSink none;
    ASSERT_TRUE(FaceRig::extract(*canon.scene, {"same"}, {expr.scene.get()}, quiet, none));
    EXPECT_EQ(none.formatAll(), "");
  }
}

}  // namespace
}  // namespace iface
