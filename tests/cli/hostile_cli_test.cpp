// The `iface` command on hostile input and hostile output paths (docs/reliability.md): every
// case is an input of the shape that once crashed, ran away or damaged files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstring>
#include <filesystem>

#include "support/test_support.h"

namespace iface {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using test::run;

std::string iface() { return test::ifaceBinary(); }

// A FaceGen TRI (docs/facegen-tri.md) of V vertices on a grid, no faces, and `stat` stat morphs
// that each move every vertex to a point with a long decimal expansion.
std::string tri(int V, int stat, bool empty_stat = false) {
  std::string s = "FRTRI003";
  auto i32 = [&](std::int32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
  auto f32 = [&](float v) { s.append(reinterpret_cast<const char*>(&v), 4); };
  int K = empty_stat ? 0 : V * stat;
  for (std::int32_t v : {V, 0, 0, 0, 0, 0, 0, 0, stat, K}) i32(v);  // V T Q LV LS X ext Md Ms K
  s.append(16, '\0');
  for (int i = 0; i < V; ++i) {
    f32(static_cast<float>(i % 50));
    f32(static_cast<float>(i / 50));
    f32(0);
  }
  for (int i = 0; i < K; ++i) {
    f32(0.1234567f * static_cast<float>(i % 97));
    f32(0.7654321f);
    f32(0.3333333f);
  }
  for (int m = 0; m < stat; ++m) {
    std::string name = "m" + std::to_string(m);
    i32(static_cast<std::int32_t>(name.size() + 1));
    s.append(name.c_str(), name.size() + 1);
    i32(empty_stat ? 0 : V);
    if (!empty_stat)
      for (int i = 0; i < V; ++i) i32(i);
  }
  return s;
}

TEST(HostileCli, ImportTriOutputIsCappedBeforeWriting) {
  // 2,000 vertices and 2,000 empty stat morphs: about 51 KB that ask for 2,001 faces of about
  // 20 KB each (40 MB), past 200 times the input (10 MB).
  std::string dir = test::tempDir("hostile_tri_cap");
  std::string bytes = tri(2000, 2000, /*empty_stat=*/true);
  test::writeText(dir + "/many.tri", bytes);
  auto r = run(iface() + " import-tri " + dir + "/many.tri -o " + dir + "/out");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("more than the output size limit of " + std::to_string(200 * bytes.size()) +
                               " bytes (200 times the TRI's size; raise it with --max-output)"));
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(HostileCli, ImportTriOntoAFullDiskLeavesNoPartialFolder) {
  // Files may be at most 40 KiB (ulimit -f; SIGXFSZ ignored so write() fails with EFBIG, as on a
  // full disk): the canonical face (short integer coordinates) fits, the morph faces do not.
  std::string dir = test::tempDir("hostile_tri_full");
  test::writeText(dir + "/head.tri", tri(2000, 2));
  auto r = run("bash -c \"trap '' XFSZ; ulimit -f 40; " + iface() + " import-tri " + dir + "/head.tri -o " + dir +
               "/out\"");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("File too large"));
  EXPECT_FALSE(fs::exists(dir + "/out"));  // was a folder of canonical.wrl alone, which extract --dir took
  auto x = run(iface() + " extract --dir " + dir + "/out -o " + dir + "/head.rig");
  EXPECT_NE(x.status, 0);
  // Without the cap the import succeeds, and an existing folder keeps its other files.
  fs::create_directories(dir + "/out2");
  test::writeText(dir + "/out2/notes.txt", "mine\n");
  auto ok = run(iface() + " import-tri " + dir + "/head.tri -o " + dir + "/out2");
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_EQ(test::readText(dir + "/out2/order.txt"), "m0\nm1\n");
  EXPECT_EQ(test::readText(dir + "/out2/notes.txt"), "mine\n");
  EXPECT_TRUE(fs::exists(dir + "/out2/m1.wrl"));
}

TEST(HostileCli, OutputNamingTheInputKeepsTheInput) {
  std::string dir = test::tempDir("hostile_same_cli");
  const std::string scene = "#VRML V2.0 utf8\nShape { geometry Box {} }\n";
  // A VRML file named .glb: convert reads it and was told to write over it.
  test::writeText(dir + "/same.glb", scene);
  auto r = run(iface() + " convert " + dir + "/same.glb -o " + dir + "/same.glb");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("is also an input of this command"));
  EXPECT_EQ(test::readText(dir + "/same.glb"), scene);
  test::writeText(dir + "/a.wrl", scene);
  auto f = run(iface() + " fmt " + dir + "/a.wrl -o " + dir + "/a.wrl");
  EXPECT_EQ(f.status, 1);
  EXPECT_EQ(test::readText(dir + "/a.wrl"), scene);
}

TEST(HostileCli, SpecialFileAtTheOutputIsNotReplaced) {
  // The /dev/null case, with a FIFO of our own: `fmt -o` used to rename a regular file over it.
  std::string dir = test::tempDir("hostile_fifo_cli");
  test::writeText(dir + "/a.wrl", "#VRML V2.0 utf8\nGroup {}\n");
  ASSERT_EQ(mkfifo((dir + "/out.wrl").c_str(), 0600), 0);
  auto r = run(iface() + " fmt " + dir + "/a.wrl -o " + dir + "/out.wrl");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("is not a regular file"));
  struct stat st {};
  ASSERT_EQ(lstat((dir + "/out.wrl").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST(HostileCli, LatinOneNamesBecomeUtf8InGltf) {
  // "Caf\xE9" is Latin-1 for "Café"; glTF JSON must be UTF-8 ("Caf\xC3\xA9"). It aborted convert.
  std::string dir = test::tempDir("hostile_latin1");
  test::writeText(dir + "/latin.wrl", "#VRML V2.0 utf8\nWorldInfo { title \"Th\xE9\xE2tre\" }\n"
                                      "DEF Caf\xE9 Transform { children Shape { geometry Box {} } }\n");
  auto r = run(iface() + " convert " + dir + "/latin.wrl -o " + dir + "/latin.gltf");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("were not UTF-8"));
  std::string json = test::readText(dir + "/latin.gltf");
  EXPECT_THAT(json, HasSubstr("\"Caf\xC3\xA9\""));
  EXPECT_THAT(json, HasSubstr("\"Th\xC3\xA9\xC3\xA2tre\""));
  EXPECT_EQ(json.find('\xE9'), std::string::npos);  // no Latin-1 byte left
}

TEST(HostileCli, DefUseDoublingIsAnErrorInConvert) {
  // 30 levels of DEF/USE doubling (2^30 instances from 1 KB) made convert abort at 15 GB.
  std::string dir = test::tempDir("hostile_doubling");
  std::string text = "#VRML V2.0 utf8\nDEF L0 Shape { geometry Box {} }\n";
  for (int i = 1; i <= 30; ++i)
    text += "DEF L" + std::to_string(i) + " Group { children [ USE L" + std::to_string(i - 1) + " USE L" +
            std::to_string(i - 1) + " ] }\n";
  test::writeText(dir + "/double.wrl", text);
  // A lower limit than the default keeps the test short; the shape of the input is the same.
  auto r = run("ulimit -v 4000000; " + iface() + " convert --max-expanded 50000 " + dir + "/double.wrl -o " + dir +
               "/double.glb");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("more than 50000 nodes once every USE and PROTO instance is expanded (the expanded-node "
                               "limit; raise it with --max-expanded)"));
  EXPECT_FALSE(fs::exists(dir + "/double.glb"));
}

TEST(HostileCli, DefChainIsBoundedInConvert) {
  // 4,000 top-level DEFs each using the previous one: DEF N_i holds N_(i-1), so the expanded
  // scene has 1 + 2 + ... + 4,000 = 8,002,000 nodes (quadratic: 60 s and 0.95 GB at n = 2,000).
  std::string dir = test::tempDir("hostile_chain");
  std::string text = "#VRML V2.0 utf8\nDEF N0 Shape { geometry Box {} }\n";
  for (int i = 1; i < 4000; ++i)
    text += "DEF N" + std::to_string(i) + " Transform { children USE N" + std::to_string(i - 1) + " }\n";
  test::writeText(dir + "/chain.wrl", text);
  auto r = run("ulimit -v 4000000; " + iface() + " convert --max-expanded 50000 " + dir + "/chain.wrl -o " + dir +
               "/chain.glb");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("more than 50000 nodes once every USE and PROTO instance is expanded"));
  // The first 200 make 1 + 2 + ... + 200 = 20,100 nodes: within the limit, converted.
  std::string small = "#VRML V2.0 utf8\nDEF N0 Shape { geometry Box {} }\n";
  for (int i = 1; i < 200; ++i)
    small += "DEF N" + std::to_string(i) + " Transform { children USE N" + std::to_string(i - 1) + " }\n";
  test::writeText(dir + "/small.wrl", small);
  auto ok = run(iface() + " convert -q --max-expanded 50000 " + dir + "/small.wrl -o " + dir + "/small.glb");
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_THAT(ok.err, HasSubstr("20100 nodes"));
}

}  // namespace
}  // namespace iface
