// Reading from files: gzip, EXTERNPROTO resolution, Inline loading, --root confinement.
#include <gtest/gtest.h>

#include <filesystem>

#include "iface/base/file_io.h"
#include "support/test_support.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

using ::testing::ElementsAre;

struct FileParse {
  std::unique_ptr<Scene> scene;
  DiagnosticSink sink;
  std::vector<std::string> lines(const std::string& dir) const {
    std::vector<std::string> out;
    for (const Diagnostic& d : sink.diagnostics()) {
      std::string s = formatDiagnostic(d);
      if (s.rfind(dir + "/", 0) == 0) s = s.substr(dir.size() + 1);
      out.push_back(s);
    }
    return out;
  }
};

FileParse parseFile(const std::string& path, ParseOptions o = {}) {
  FileParse f;
  f.scene = parseVrmlFile(path, o, f.sink);
  return f;
}

TEST(Files, GzipByContentAndExtension) {
  std::string dir = test::tempDir("files_gz");
  std::string text = "#VRML V2.0 utf8\nGroup { children Shape { geometry Box {} } }\n";
  for (const char* name : {"a.wrl.gz", "b.wrz", "c.wrl"}) {
    test::writeText(dir + "/" + name, gzipCompress(text));
    auto f = parseFile(dir + "/" + name);
    EXPECT_FALSE(f.sink.hasErrors()) << name;
    EXPECT_EQ(f.scene->root.rootNodes().size(), 1u) << name;
  }
}

TEST(Files, GzipCapIsAnError) {
  std::string dir = test::tempDir("files_gzcap");
  std::string text = "#VRML V2.0 utf8\n" + std::string(100000, ' ') + "Group {}\n";
  test::writeText(dir + "/big.wrl.gz", gzipCompress(text));
  ParseOptions o;
  o.max_input_bytes = 50000;
  auto f = parseFile(dir + "/big.wrl.gz", o);
  EXPECT_THAT(f.lines(dir), ElementsAre("big.wrl.gz: error: gzip data inflates to more than 50000 bytes (the input "
                                        "size cap)"));
}

TEST(Files, MissingFile) {
  auto f = parseFile("/nonexistent/dir/x.wrl");
  ASSERT_TRUE(f.sink.hasErrors());
  EXPECT_NE(formatDiagnostic(f.sink.diagnostics()[0]).find("x.wrl: error: cannot read file"), std::string::npos);
}

TEST(Files, ExternProtoFromLocalFileWithFragment) {
  std::string dir = test::tempDir("files_ep");
  std::filesystem::create_directories(dir + "/lib");
  test::writeText(dir + "/lib/parts.wrl",
                  "#VRML V2.0 utf8\nPROTO First [ field SFFloat r 1 ] { Sphere { radius IS r } }\n"
                  "PROTO Ball [ exposedField SFColor c 1 0 0 field SFFloat r 0.5 ] {\n"
                  "  Shape { appearance Appearance { material Material { diffuseColor IS c } } geometry Sphere { radius IS r } }\n}\n");
  test::writeText(dir + "/main.wrl",
                  "#VRML V2.0 utf8\nEXTERNPROTO Ball [ exposedField SFColor c field SFFloat r ] \"lib/parts.wrl#Ball\"\n"
                  "EXTERNPROTO Geo [ field SFFloat r ] [ \"missing.wrl\" \"lib/parts.wrl\" ]\n"
                  "Ball { c 0 0 1 }\nShape { geometry Geo { r 2 } }\n");
  auto f = parseFile(dir + "/main.wrl");
  EXPECT_TRUE(f.sink.diagnostics().empty()) << f.sink.formatAll();
  const ProtoDecl* ball = f.scene->root.statements[0].proto;
  ASSERT_NE(ball->resolved, nullptr);
  EXPECT_EQ(ball->resolved->name, "Ball");
  EXPECT_EQ(ball->resolved_url, "lib/parts.wrl#Ball");
  const ProtoDecl* geo = f.scene->root.statements[1].proto;
  ASSERT_NE(geo->resolved, nullptr);
  EXPECT_EQ(geo->resolved->name, "First");  // no fragment: the file's first PROTO
  // The instance's unset field takes the implementation's default.
  Node* inst = f.scene->root.rootNodes()[0];
  EXPECT_EQ(inst->value("r").asFloat(), 0.5f);
}

TEST(Files, ExternProtoInterfaceMismatch) {
  std::string dir = test::tempDir("files_ep_bad");
  test::writeText(dir + "/p.wrl", "#VRML V2.0 utf8\nPROTO P [ field SFFloat r 1 ] { Group {} }\n");
  test::writeText(dir + "/main.wrl",
                  "#VRML V2.0 utf8\nEXTERNPROTO P [ field SFInt32 r field SFBool extra ] \"p.wrl\"\n");
  auto f = parseFile(dir + "/main.wrl");
  EXPECT_THAT(f.lines(dir),
              ElementsAre("main.wrl:2:54: error: EXTERNPROTO P declares field SFInt32 'r', but PROTO P has field SFFloat",
                          "main.wrl:2:54: error: EXTERNPROTO P declares 'extra', which PROTO P in '" + dir +
                              "/p.wrl' does not have"));
}

TEST(Files, ErrorsInTheExternalFileHaveTheirOwnPosition) {
  std::string dir = test::tempDir("files_ep_err");
  test::writeText(dir + "/p.wrl", "#VRML V2.0 utf8\nPROTO P [] { Group { bogus 1 } }\n");
  test::writeText(dir + "/main.wrl", "#VRML V2.0 utf8\nEXTERNPROTO P [] \"p.wrl#P\"\nP {}\n");
  auto f = parseFile(dir + "/main.wrl");
  EXPECT_THAT(f.lines(dir), ElementsAre("p.wrl:2:22: error: unknown field 'bogus' in Group"));
}

TEST(Files, ExternProtoCycleIsDetected) {
  std::string dir = test::tempDir("files_ep_cycle");
  test::writeText(dir + "/a.wrl", "#VRML V2.0 utf8\nEXTERNPROTO B [] \"b.wrl#B\"\nPROTO A [] { Group {} }\n");
  test::writeText(dir + "/b.wrl", "#VRML V2.0 utf8\nEXTERNPROTO A [] \"a.wrl#A\"\nPROTO B [] { Group {} }\n");
  auto f = parseFile(dir + "/a.wrl");
  ASSERT_TRUE(f.sink.hasErrors());
  std::string all = f.sink.formatAll();
  EXPECT_NE(all.find("is already being read: the files refer to each other in a cycle"), std::string::npos) << all;
}

TEST(Files, RemoteUrlsAreNeverFetched) {
  auto p = test::parse("#VRML V2.0 utf8\nEXTERNPROTO R [] \"https://example.com/r.wrl#R\"\n");
  EXPECT_FALSE(p.sink.hasErrors());
  EXPECT_THAT(p.lines(), ElementsAre("2:18: warning: EXTERNPROTO R is not resolved (\"https://example.com/r.wrl#R\"); "
                                     "remote urls are never fetched; its instances are checked against the declared "
                                     "interface only"));
}

TEST(Files, RootConfinesUrls) {
  std::string dir = test::tempDir("files_root");
  std::filesystem::create_directories(dir + "/jail");
  test::writeText(dir + "/secret.wrl", "#VRML V2.0 utf8\nPROTO S [] { Group {} }\n");
  test::writeText(dir + "/jail/main.wrl", "#VRML V2.0 utf8\nEXTERNPROTO S [] \"../secret.wrl#S\"\nS {}\n");
  ParseOptions o;
  ResolverOptions ro;
  ro.root = dir + "/jail";
  o.resolver = std::make_shared<FileResolver>(ro);
  auto f = parseFile(dir + "/jail/main.wrl", o);
  EXPECT_THAT(f.lines(dir), ElementsAre("jail/main.wrl:2:18: error: url '../secret.wrl#S' of EXTERNPROTO S resolves outside "
                                        "the --root directory " + std::filesystem::weakly_canonical(dir + "/jail").string()));
  // Without --root the same file resolves.
  auto g = parseFile(dir + "/jail/main.wrl");
  EXPECT_FALSE(g.sink.hasErrors()) << g.sink.formatAll();
}

TEST(Files, InlineOnRequestWithCycleDetection) {
  std::string dir = test::tempDir("files_inline");
  test::writeText(dir + "/part.wrl", "#VRML V2.0 utf8\nShape { geometry Box {} }\n");
  test::writeText(dir + "/main.wrl", "#VRML V2.0 utf8\nInline { url \"part.wrl\" }\nInline { url \"nothere.wrl\" }\n");
  ParseOptions o;
  o.load_inlines = true;
  auto f = parseFile(dir + "/main.wrl", o);
  EXPECT_FALSE(f.sink.hasErrors()) << f.sink.formatAll();
  ASSERT_EQ(f.scene->inlined.size(), 1u);
  EXPECT_EQ(f.scene->inlined[0].second->root.rootNodes().size(), 1u);
  EXPECT_THAT(f.lines(dir), ElementsAre("main.wrl:3:10: warning: Inline url not loaded (no local file found)"));

  test::writeText(dir + "/self.wrl", "#VRML V2.0 utf8\nInline { url \"self.wrl\" }\n");
  auto c = parseFile(dir + "/self.wrl", o);
  EXPECT_THAT(c.lines(dir), ElementsAre("self.wrl:2:10: error: Inline 'self.wrl' includes a file that is already being "
                                        "read: the Inlines form a cycle"));
  // Not loading inlines: no diagnostics at all.
  auto n = parseFile(dir + "/self.wrl");
  EXPECT_TRUE(n.sink.diagnostics().empty());
}

TEST(Files, HostileInputIsBounded) {
  // Deep nesting stops at the limit with one error instead of exhausting the stack.
  std::string deep = "#VRML V2.0 utf8\n";
  for (int i = 0; i < 100000; ++i) deep += "Group { children ";
  auto p = test::parse(deep);
  ASSERT_TRUE(p.sink.hasErrors());
  EXPECT_NE(p.all().find("nested more than 512 levels deep"), std::string::npos);
  // Many tiny nodes stop at the node limit.
  ParseOptions o;
  o.max_nodes = 1000;
  std::string many = "#VRML V2.0 utf8\n";
  for (int i = 0; i < 5000; ++i) many += "Group{}";
  auto q = test::parse(many, o);
  EXPECT_NE(q.all().find("more than 1000 nodes (the node count limit)"), std::string::npos);
  // A huge declared image fails at once instead of allocating.
  auto r = test::parse("#VRML V2.0 utf8\nShape { appearance Appearance { texture PixelTexture { image 100000 100000 3 0 } } }");
  EXPECT_NE(r.all().find("more than the rest of the file can hold"), std::string::npos);
}

}  // namespace
}  // namespace iface
