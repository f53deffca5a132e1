// `iface render` and `iface sheet` as users run them: outputs, sizes, exit codes and messages.
// The rig comes from the sample head the build generates (docs/sample-head.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include "iface/render/image.h"
#include "support/test_support.h"

namespace iface {
namespace {

std::string q(const std::string& s) {
  return "'" + s + "'";
}

std::string iface() {
  return q(test::ifaceBinary());
}

std::string headDir() {
  return test::binaryDir() + "/samples/head";
}

// A rig extracted from the sample head, once per test process.
const std::string& rigPath() {
  static const std::string path = [] {
    std::string dir = test::tempDir("render-cli-" + std::to_string(::getpid()));
    std::string rig = dir + "/head.rig";
    auto r = test::run(iface() + " extract --dir " + q(headDir()) + " -o " + q(rig));
    EXPECT_EQ(r.status, 0) << r.err;
    return rig;
  }();
  return path;
}

std::string outDir() {
  static const std::string dir = test::tempDir("render-cli-out-" + std::to_string(::getpid()));
  return dir;
}

TEST(RenderCli, WrlToPngOfTheAskedSize) {
  std::string out = outDir() + "/canonical.png";
  auto r = test::run(iface() + " render " + q(headDir() + "/canonical.wrl") + " -o " + q(out) + " --size 64x48");
  ASSERT_EQ(r.status, 0) << r.err;
  auto img = loadImageFile(out);
  ASSERT_TRUE(img.ok()) << img.error();
  EXPECT_EQ(img->image.width, 64);
  EXPECT_EQ(img->image.height, 48);
}

TEST(RenderCli, RigIsRecognisedByItsMagicWhateverItsName) {
  // The rig copied to a name without the .rig extension is still read as a rig.
  std::string renamed = outDir() + "/face.bin";
  test::writeText(renamed, test::readText(rigPath()));
  std::string out = outDir() + "/smile.png";
  auto r = test::run(iface() + " render " + q(renamed) + " --set smile_left=1 -o " + q(out) + " --size 32x32");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(loadImageFile(out).ok());
}

TEST(RenderCli, PosesDifferFromTheCanonicalFace) {
  std::string a = outDir() + "/rest.png", b = outDir() + "/ahh.png";
  ASSERT_EQ(test::run(iface() + " render " + q(rigPath()) + " -o " + q(a) + " --size 48x48").status, 0);
  ASSERT_EQ(test::run(iface() + " render " + q(rigPath()) + " --set mouth_ahh=1 -o " + q(b) + " --size 48x48").status,
            0);
  EXPECT_NE(loadImageFile(a)->image.rgba, loadImageFile(b)->image.rgba);
  // All-zero weights are the canonical face: the same picture as no weights.
  std::string c = outDir() + "/zeros.png";
  ASSERT_EQ(test::run(iface() + " render " + q(rigPath()) + " --weights \"0 0 0\" -o " + q(c) + " --size 48x48").status,
            0);
  EXPECT_EQ(loadImageFile(a)->image.rgba, loadImageFile(c)->image.rgba);
}

TEST(RenderCli, UsageErrorsExitTwo) {
  const std::string wrl = q(headDir() + "/canonical.wrl"), png = q(outDir() + "/x.png");
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"render " + wrl, "no output"},
      {"render -o " + png, "expected one input"},
      {"render " + wrl + " -o " + png + " --view sideways", "--view"},
      {"render " + wrl + " -o " + png + " --size 0x10", "--size"},
      {"render " + wrl + " -o " + png + " --size 10x99999", "--size"},
      {"render " + wrl + " -o " + png + " --samples 9", "--samples"},
      {"render " + wrl + " -o " + png + " --background 1,2,3", "--background"},
      {"render " + wrl + " -o " + png + " --set smile_left=1", "need a RIG"},
      {"render " + q(rigPath()) + " -o " + png + " --set nobody=1", "unknown expression"},
      {"sheet " + q(rigPath()), "no output"},
      {"sheet " + q(rigPath()) + " -o " + png + " --columns 0", "--columns"},
  };
  for (const Case& c : cases) {
    auto r = test::run(iface() + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
}

TEST(RenderCli, InputAndOutputErrorsExitOne) {
  auto missing = test::run(iface() + " render " + q(outDir() + "/none.wrl") + " -o " + q(outDir() + "/x.png"));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("none.wrl"), std::string::npos) << missing.err;
  auto unwritable =
      test::run(iface() + " render " + q(headDir() + "/canonical.wrl") + " -o /nonexistent-dir/x.png --size 8x8");
  EXPECT_EQ(unwritable.status, 1);
  EXPECT_NE(unwritable.err.find("iface render: error:"), std::string::npos) << unwritable.err;
  auto not_rig = test::run(iface() + " sheet " + q(headDir() + "/canonical.wrl") + " -o " + q(outDir() + "/x.png"));
  EXPECT_EQ(not_rig.status, 1);
  EXPECT_NE(not_rig.err.find("not a rig"), std::string::npos) << not_rig.err;
}

TEST(RenderCli, SheetLayoutByHand) {
  // 17 expressions + the canonical tile = 18 tiles in 6 columns = 3 rows. Tiles 100x80 with a
  // 6-pixel gap around each and a label strip under each (the font's height at scale 1 plus 4
  // pixels above and below): width 6 * (100 + 6) + 6 = 642, height 3 * (80 + strip + 6) + 6.
  std::string out = outDir() + "/sheet.png";
  auto r = test::run(iface() + " sheet " + q(rigPath()) + " -o " + q(out) + " --size 100x80 --columns 6 --samples 1");
  ASSERT_EQ(r.status, 0) << r.err;
  auto img = loadImageFile(out);
  ASSERT_TRUE(img.ok()) << img.error();
  const int strip = textHeight("Ag", 1) + 8;
  EXPECT_EQ(img->image.width, 642);
  EXPECT_EQ(img->image.height, 3 * (80 + strip + 6) + 6);
  // The first label ("canonical") draws light pixels into the first strip.
  int light = 0;
  for (int y = 6 + 80; y < 6 + 80 + strip; ++y)
    for (int x = 6; x < 106; ++x) light += img->image.at(x, y).r > 200 ? 1 : 0;
  EXPECT_GT(light, 20);
}

TEST(RenderCli, HelpExitsZero) {
  for (const char* verb : {"render", "sheet"}) {
    auto r = test::run(iface() + " " + verb + " --help");
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find(std::string("usage: iface ") + verb), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace iface
