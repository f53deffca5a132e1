// --root, special files and size caps for every verb that reads resources, as users run them:
// textures in convert and render, sounds and textures in `check --resources`, includes in
// weights. Each refusal is an error at the url's FILE:LINE:COL and nothing outside is embedded.
//
// The executable has a ctest TIMEOUT, and each command runs under timeout(1): a read that blocked
// on a FIFO fails by the timeout instead of hanging the suite.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "support/test_support.h"

namespace iface {
namespace {

namespace fs = std::filesystem;
using test::run;
using ::testing::HasSubstr;
using ::testing::Not;

std::string iface() { return "timeout 30 " + test::ifaceBinary(); }

// A small PNG-signed file (signature, IHDR, IDAT, IEND chunks). `convert` embeds PNG files byte
// for byte, so finding its IDAT bytes in a .glb shows that the file was read.
std::string tinyPng() {
  static const unsigned char kPng[] = {
      0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00,
      0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x02, 0x00, 0x00, 0x00, 0x90, 0x77, 0x53, 0xDE, 0x00, 0x00, 0x00,
      0x0C, 0x49, 0x44, 0x41, 0x54, 0x08, 0xD7, 0x63, 0xF8, 0xCF, 0xC0, 0x00, 0x00, 0x03, 0x01, 0x01, 0x00, 0x18,
      0xDD, 0x8D, 0xB0, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4E, 0x44, 0xAE, 0x42, 0x60, 0x82};
  return std::string(reinterpret_cast<const char*>(kPng), sizeof kPng);
}

// 1-based column of `needle` on 1-based line `line` of `text`, worked out from the text.
int columnOf(const std::string& text, int line, const std::string& needle) {
  std::size_t start = 0;
  for (int i = 1; i < line; ++i) start = text.find('\n', start) + 1;
  return static_cast<int>(text.find(needle, start) - start + 1);
}

class ResolverCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::weakly_canonical(test::tempDir("resolver_cli")).string();
    jail_ = dir_ + "/jail";
    out_ = dir_ + "/outside";
    fs::create_directories(jail_);
    fs::create_directories(out_);
    test::writeText(out_ + "/secret.png", tinyPng());
    test::writeText(out_ + "/secret.wav", "RIFF....WAVE secret");
    test::writeText(out_ + "/secret.script", "SECRET !!!\n");
    for (const char* ext : {".png", ".wav", ".script"})
      fs::create_symlink("../outside/secret" + std::string(ext), jail_ + "/link" + ext);
  }
  std::vector<std::string> escapes(const std::string& ext) const {
    return {"../outside/secret" + ext, out_ + "/secret" + ext, "file://" + out_ + "/secret" + ext, "link" + ext};
  }
  // A textured square (three lines; the url on line 3).
  std::string texturedScene(const std::string& url) const {
    return "#VRML V2.0 utf8\nShape {\n  appearance Appearance { texture ImageTexture { url \"" + url +
           "\" } }\n  geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0 ] } coordIndex [ 0 1 2 ] "
           "texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1 ] } }\n}\n";
  }
  std::string dir_, jail_, out_;
};

bool hasConvert() { return run(test::ifaceBinary() + " convert --help").status == 0; }

TEST_F(ResolverCli, ConvertKeepsTexturesInsideTheRoot) {
  if (!hasConvert()) GTEST_SKIP() << "built without the glTF exporter";
  const std::string secret_idat = tinyPng().substr(33, 24);
  // Without --root the texture is embedded: the search below can see it.
  test::writeText(jail_ + "/main.wrl", texturedScene("../outside/secret.png"));
  auto open = run(iface() + " convert " + jail_ + "/main.wrl -o " + dir_ + "/open.glb");
  ASSERT_EQ(open.status, 0) << open.err;
  EXPECT_THAT(test::readText(dir_ + "/open.glb"), HasSubstr(secret_idat));
  for (const std::string& url : escapes(".png")) {
    std::string text = texturedScene(url);
    test::writeText(jail_ + "/main.wrl", text);
    fs::remove(dir_ + "/out.glb");
    auto r = run(iface() + " convert --root " + jail_ + " " + jail_ + "/main.wrl -o " + dir_ + "/out.glb");
    EXPECT_EQ(r.status, 1) << url << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(jail_ + "/main.wrl:3:" + std::to_string(columnOf(text, 3, "url")) +
                                 ": error: ImageTexture url '" + url + "' resolves outside the --root directory " +
                                 jail_))
        << url;
    if (fs::exists(dir_ + "/out.glb")) {
      EXPECT_THAT(test::readText(dir_ + "/out.glb"), Not(HasSubstr(secret_idat)));
    }
  }
}

TEST_F(ResolverCli, RenderKeepsTexturesInsideTheRoot) {
  for (const std::string& url : escapes(".png")) {
    std::string text = texturedScene(url);
    test::writeText(jail_ + "/main.wrl", text);
    auto r = run(iface() + " render --root " + jail_ + " " + jail_ + "/main.wrl --size 8x8 -o " + dir_ + "/out.png");
    EXPECT_EQ(r.status, 1) << url << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(jail_ + "/main.wrl:3:" + std::to_string(columnOf(text, 3, "url")) +
                                 ": error: ImageTexture url '" + url + "' resolves outside the --root directory"))
        << url;
  }
}

TEST_F(ResolverCli, CheckResourcesKeepsSoundsInsideTheRoot) {
  for (const std::string& url : escapes(".wav")) {
    std::string text = "#VRML V2.0 utf8\nSound {\n  source AudioClip { url \"" + url + "\" }\n}\n";
    test::writeText(jail_ + "/main.wrl", text);
    // Plain check does not read sounds; --resources does, under the root.
    EXPECT_EQ(run(iface() + " check --root " + jail_ + " " + jail_ + "/main.wrl").status, 0) << url;
    auto r = run(iface() + " check --resources --root " + jail_ + " " + jail_ + "/main.wrl");
    EXPECT_EQ(r.status, 1) << url << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(jail_ + "/main.wrl:3:" + std::to_string(columnOf(text, 3, "url")) +
                                 ": error: AudioClip url '" + url + "' resolves outside the --root directory"))
        << url;
  }
  // Without --root the same url is read, and a missing one is a warning.
  test::writeText(jail_ + "/main.wrl", "#VRML V2.0 utf8\nSound { source AudioClip { url \"../outside/secret.wav\" } }\n"
                                       "Sound { source AudioClip { url \"nothere.wav\" } }\n");
  auto r = run(iface() + " check --resources " + jail_ + "/main.wrl");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("main.wrl:3:"));
  EXPECT_THAT(r.err, HasSubstr("warning: AudioClip: no url could be read ('nothere.wav' does not exist)"));
}

TEST_F(ResolverCli, WeightsKeepsIncludesInsideTheRoot) {
  test::writeText(dir_ + "/canonical.wrl", "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord DEF C Coordinate "
                                           "{ point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }\n");
  test::writeText(dir_ + "/a.wrl", "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord DEF C Coordinate "
                                   "{ point [ 0 0 1, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }\n");
  test::writeText(dir_ + "/order.txt", "a\n");
  auto e = run(test::ifaceBinary() + " extract --dir " + dir_ + " -o " + dir_ + "/f.rig");
  ASSERT_EQ(e.status, 0) << e.err;
  test::writeText(jail_ + "/x.act", "Action A 0 1 0\n  a 0 0 inf 0 constant 1\n");
  for (const std::string& url : escapes(".script")) {
    std::string text = "group g alpha 1\nat 0 start A in g\ninclude \"" + url + "\"\n";
    test::writeText(jail_ + "/s.script", text);
    auto r = run(iface() + " weights " + dir_ + "/f.rig --root " + jail_ + " --actions " + jail_ + "/x.act --script " +
                 jail_ + "/s.script --csv");
    EXPECT_EQ(r.status, 1) << url << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(jail_ + "/s.script:3:" + std::to_string(columnOf(text, 3, "\"")) +
                                 ": error: cannot include '" + url + "': resolves outside the --root directory"))
        << url;
    EXPECT_THAT(r.err, Not(HasSubstr("SECRET")));
  }
}

TEST_F(ResolverCli, FifoAndDeviceUrlsDoNotHangOrRead) {
  ASSERT_EQ(::mkfifo((jail_ + "/pipe.wrl").c_str(), 0600), 0);
  // EXTERNPROTO is read by default: `check` used to block forever in open() here.
  std::string text = "#VRML V2.0 utf8\nEXTERNPROTO P [] \"pipe.wrl\"\n";
  test::writeText(jail_ + "/main.wrl", text);
  auto r = run(iface() + " check " + jail_ + "/main.wrl");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("main.wrl:2:" + std::to_string(columnOf(text, 2, "\"")) +
                               ": error: url 'pipe.wrl' of EXTERNPROTO P is a FIFO, not a regular file"));
  // /dev/zero as a texture under --max-size: refused as a device, nothing read.
  std::string tex = texturedScene("/dev/zero");
  test::writeText(jail_ + "/tex.wrl", tex);
  auto c = run(iface() + " check --resources --max-size 1000000 " + jail_ + "/tex.wrl");
  EXPECT_EQ(c.status, 1) << c.err;
  EXPECT_THAT(c.err, HasSubstr("tex.wrl:3:" + std::to_string(columnOf(tex, 3, "url")) +
                               ": error: ImageTexture url '/dev/zero' is a character device, not a regular file"));
  if (hasConvert()) {
    auto v = run(iface() + " convert --max-size 1000000 " + jail_ + "/tex.wrl -o " + dir_ + "/z.glb");
    EXPECT_EQ(v.status, 1) << v.err;
    EXPECT_THAT(v.err, HasSubstr("error: ImageTexture url '/dev/zero' is a character device, not a regular file"));
  }
}

TEST_F(ResolverCli, TextureOverTheCapIsRefusedFromItsSize) {
  // A sparse 2 GiB texture: refused by its size, not read. Unit: bytes.
  test::writeText(jail_ + "/huge.png", "");
  fs::resize_file(jail_ + "/huge.png", std::uintmax_t{2} << 30);
  std::string tex = texturedScene("huge.png");
  test::writeText(jail_ + "/tex.wrl", tex);
  auto c = run(iface() + " check --resources --max-size 1000000 " + jail_ + "/tex.wrl");
  EXPECT_EQ(c.status, 1) << c.err;
  EXPECT_THAT(c.err, HasSubstr("tex.wrl:3:" + std::to_string(columnOf(tex, 3, "url")) +
                               ": error: ImageTexture url 'huge.png' is larger than 1000000 bytes (the input size cap)"));
}

}  // namespace
}  // namespace iface
