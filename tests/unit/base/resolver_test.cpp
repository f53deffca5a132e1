// The resource resolver: url syntax, confinement (--root) for every kind of resource a reader
// asks for, regular files only (FIFOs and devices refused without blocking), the size cap applied
// before reading, and the in-memory resolver.
//
// This executable runs with a ctest TIMEOUT: a FIFO that blocked would fail it by the timeout,
// not by a timing assertion.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "iface/base/file_io.h"
#include "iface/base/resolver.h"
#include "iface/render/texture.h"
#include "iface/scene/resources.h"
#include "parsers/anim/load.h"
#include "parsers/anim/script_parser.h"
#include "parsers/vrml97/parser.h"
#include "support/test_support.h"

namespace iface {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// ------------------------------------------------------------------ url syntax

TEST(ParseUrl, Kinds) {
  EXPECT_EQ(parseUrl("a/b.wrl").kind, ParsedUrl::Kind::kPath);
  EXPECT_EQ(parseUrl("a/b.wrl").path, "a/b.wrl");
  EXPECT_EQ(parseUrl("/abs/b.wrl#P").path, "/abs/b.wrl");
  EXPECT_EQ(parseUrl("/abs/b.wrl#P").fragment, "P");
  EXPECT_EQ(parseUrl("file:///abs/my%20b.wrl").path, "/abs/my b.wrl");
  EXPECT_EQ(parseUrl("FILE://localhost/abs/b.wrl").path, "/abs/b.wrl");
  EXPECT_EQ(parseUrl("file:rel.wrl").path, "rel.wrl");
  EXPECT_EQ(parseUrl("file://otherhost/abs/b.wrl").kind, ParsedUrl::Kind::kOther);
  EXPECT_EQ(parseUrl("HTTPS://example.com/x.wrl").kind, ParsedUrl::Kind::kRemote);
  EXPECT_EQ(parseUrl("ftp://example.com/x.wrl").kind, ParsedUrl::Kind::kRemote);
  EXPECT_EQ(parseUrl("urn:web3d:vrml97:node:Box").kind, ParsedUrl::Kind::kUrn);
  EXPECT_EQ(parseUrl("javascript: function f() {}").kind, ParsedUrl::Kind::kOther);
  EXPECT_EQ(parseUrl("").kind, ParsedUrl::Kind::kOther);
  EXPECT_EQ(parseUrl("a%00b").kind, ParsedUrl::Kind::kOther);  // a NUL would cut the path short
  EXPECT_EQ(parseUrl("c:/x.wrl").kind, ParsedUrl::Kind::kPath);  // a drive letter, not a scheme
}

TEST(Resolver, RemoteUrlsAreNeverFetched) {
  FileResolver r;
  for (const char* u : {"http://127.0.0.1:1/x.wrl", "https://example.com/x.png", "ftp://example.com/x.wav"}) {
    Result<Resource> got = r.fetch({u, "", ResourceKind::kTexture});
    ASSERT_FALSE(got.ok()) << u;
    EXPECT_EQ(got.code(), ErrorCode::kRemote) << u;
  }
}

// ------------------------------------------------------------------ the layout of the confinement tests
//
//   DIR/outside/secret.*          what must never be read
//   DIR/jail/                     the root
//   DIR/jail/inside.*             what may be read
//   DIR/jail/link.*  -> ../outside/secret.*   a symbolic link pointing out
//   DIR/jail/linkdir -> ../outside            a directory link pointing out
struct Layout {
  std::string dir, jail, outside;
  // One url per way out: "..", an absolute path, a file: url, a link to a file, a link to a dir.
  std::vector<std::string> escapes(const std::string& ext) const {
    return {"../outside/secret" + ext, outside + "/secret" + ext, "file://" + outside + "/secret" + ext,
            "link" + ext, "linkdir/secret" + ext};
  }
};

Layout makeLayout(const std::string& name, const std::vector<std::pair<std::string, std::string>>& secrets) {
  Layout l;
  l.dir = fs::weakly_canonical(test::tempDir(name)).string();
  l.jail = l.dir + "/jail";
  l.outside = l.dir + "/outside";
  fs::create_directories(l.jail);
  fs::create_directories(l.outside);
  for (const auto& [ext, text] : secrets) {
    test::writeText(l.outside + "/secret" + ext, text);
    fs::create_symlink("../outside/secret" + ext, l.jail + "/link" + ext);
  }
  fs::create_directory_symlink("../outside", l.jail + "/linkdir");
  return l;
}

// A FileResolver confined to the jail that records every file it opens.
struct Audited {
  std::shared_ptr<FileResolver> resolver;
  std::shared_ptr<std::vector<std::string>> opened = std::make_shared<std::vector<std::string>>();
  explicit Audited(const std::string& root, std::size_t cap = kDefaultMaxInputBytes) {
    ResolverOptions o;
    o.root = root;
    o.max_bytes = cap;
    auto log = opened;
    o.on_open = [log](const std::string& p) { log->push_back(p); };
    resolver = std::make_shared<FileResolver>(o);
  }
  // No opened file lies outside `root` once links are resolved.
  bool nothingOutside(const std::string& root) const {
    for (const std::string& p : *opened) {
      std::string c = fs::weakly_canonical(p).string();
      if (c.rfind(root + "/", 0) != 0) return false;
    }
    return true;
  }
};

// 1-based column of the first `needle` on line `line` (1-based) of `text`: computed from the
// text itself, independently of the parser.
std::uint32_t columnOf(const std::string& text, std::uint32_t line, const std::string& needle) {
  std::size_t start = 0;
  for (std::uint32_t i = 1; i < line; ++i) start = text.find('\n', start) + 1;
  return static_cast<std::uint32_t>(text.find(needle, start) - start + 1);
}

struct Expect {
  std::string file;
  std::uint32_t line, col;
};

// Exactly one error, at the place, saying the url leaves the root.
void expectOneOutsideError(const DiagnosticSink& sink, const Expect& at, const std::string& url) {
  std::vector<Diagnostic> errors;
  for (const Diagnostic& d : sink.diagnostics())
    if (d.severity == Severity::kError) errors.push_back(d);
  ASSERT_EQ(errors.size(), 1u) << url << "\n" << sink.formatAll();
  const Diagnostic& e = errors[0];
  EXPECT_EQ(fileName(e.loc.file), at.file) << url;
  EXPECT_EQ(e.loc.line, at.line) << url;
  EXPECT_EQ(e.loc.col, at.col) << url;
  EXPECT_THAT(e.message, HasSubstr("'" + url + "'")) << url;
  EXPECT_THAT(e.message, HasSubstr("resolves outside the --root directory")) << url;
}

// ------------------------------------------------------------------ one test per kind of resource

TEST(Confinement, ExternProto) {
  Layout l = makeLayout("confine_ep", {{".wrl", "#VRML V2.0 utf8\nPROTO S [] { Group {} }\n"}});
  test::writeText(l.jail + "/inside.wrl", "#VRML V2.0 utf8\nPROTO S [] { Group {} }\n");
  for (const std::string& url : l.escapes(".wrl")) {
    std::string text = "#VRML V2.0 utf8\nEXTERNPROTO S [] \"" + url + "#S\"\nS {}\n";
    test::writeText(l.jail + "/main.wrl", text);
    Audited a(l.jail);
    ParseOptions o;
    o.resolver = a.resolver;
    DiagnosticSink sink;
    auto scene = parseVrmlFile(l.jail + "/main.wrl", o, sink);
    expectOneOutsideError(sink, {l.jail + "/main.wrl", 2, columnOf(text, 2, "\"")}, url + "#S");
    EXPECT_TRUE(a.nothingOutside(l.jail)) << url;
    EXPECT_EQ(a.opened->size(), 1u) << url;  // main.wrl alone
  }
  // The same declaration naming a file inside the root resolves.
  test::writeText(l.jail + "/main.wrl", "#VRML V2.0 utf8\nEXTERNPROTO S [] \"inside.wrl#S\"\nS {}\n");
  Audited a(l.jail);
  ParseOptions o;
  o.resolver = a.resolver;
  DiagnosticSink sink;
  auto scene = parseVrmlFile(l.jail + "/main.wrl", o, sink);
  EXPECT_TRUE(sink.diagnostics().empty()) << sink.formatAll();
  EXPECT_NE(scene->root.statements[0].proto->resolved, nullptr);
}

TEST(Confinement, Inline) {
  Layout l = makeLayout("confine_inline", {{".wrl", "#VRML V2.0 utf8\nShape { geometry Box {} }\n"}});
  for (const std::string& url : l.escapes(".wrl")) {
    std::string text = "#VRML V2.0 utf8\nGroup { children [\n  Inline { url \"" + url + "\" }\n] }\n";
    test::writeText(l.jail + "/main.wrl", text);
    Audited a(l.jail);
    ParseOptions o;
    o.resolver = a.resolver;
    o.load_inlines = true;
    DiagnosticSink sink;
    auto scene = parseVrmlFile(l.jail + "/main.wrl", o, sink);
    expectOneOutsideError(sink, {l.jail + "/main.wrl", 3, columnOf(text, 3, "url")}, url);
    EXPECT_TRUE(scene->inlined.empty()) << url;
    EXPECT_TRUE(a.nothingOutside(l.jail)) << url;
  }
}

TEST(Confinement, Texture) {
  // The renderer's texture cache (the glTF exporter goes through the same fetchUrlField; the
  // command-line tests cover `convert`).
  Layout l = makeLayout("confine_tex", {{".png", "not really a png"}});
  for (const std::string& url : l.escapes(".png")) {
    std::string text = "#VRML V2.0 utf8\nShape {\n  appearance Appearance { texture ImageTexture { url \"" + url +
                       "\" } }\n  geometry Box {}\n}\n";
    test::writeText(l.jail + "/main.wrl", text);
    Audited a(l.jail);
    ParseOptions o;
    o.resolver = a.resolver;
    DiagnosticSink sink;
    auto scene = parseVrmlFile(l.jail + "/main.wrl", o, sink);
    ASSERT_FALSE(sink.hasErrors()) << sink.formatAll();
    const Node* tex = scene->root.rootNodes()[0]->child("appearance")->child("texture");
    TextureCache cache(a.resolver, l.jail);
    EXPECT_EQ(cache.get(*tex, sink), nullptr);
    expectOneOutsideError(sink, {l.jail + "/main.wrl", 3, columnOf(text, 3, "url")}, url);
    EXPECT_TRUE(a.nothingOutside(l.jail)) << url;
  }
}

TEST(Confinement, Audio) {
  Layout l = makeLayout("confine_audio", {{".wav", "RIFF secret"}});
  test::writeText(l.jail + "/inside.wav", "RIFF inside");
  for (const std::string& url : l.escapes(".wav")) {
    std::string text = "#VRML V2.0 utf8\nSound {\n  source AudioClip { url [ \"" + url + "\" \"inside.wav\" ] }\n}\n";
    test::writeText(l.jail + "/main.wrl", text);
    Audited a(l.jail);
    ParseOptions o;
    o.resolver = a.resolver;
    DiagnosticSink sink;
    auto scene = parseVrmlFile(l.jail + "/main.wrl", o, sink);
    ASSERT_FALSE(sink.hasErrors()) << sink.formatAll();
    const Node* clip = scene->root.rootNodes()[0]->child("source");
    // A refusal ends the url list: the allowed second url is not used instead (clause 4.5.2 tries
    // the next url only when one cannot be loaded, not when it is forbidden).
    EXPECT_FALSE(fetchAudioClip(*clip, *a.resolver, sink).has_value());
    expectOneOutsideError(sink, {l.jail + "/main.wrl", 3, columnOf(text, 3, "url")}, url);
    EXPECT_TRUE(a.nothingOutside(l.jail)) << url;
  }
  // Inside the root the clip's bytes come back with their resolved name.
  std::string text = "#VRML V2.0 utf8\nSound { source AudioClip { url [ \"missing.wav\" \"inside.wav\" ] } }\n";
  test::writeText(l.jail + "/main.wrl", text);
  Audited a(l.jail);
  ParseOptions o;
  o.resolver = a.resolver;
  DiagnosticSink sink;
  auto scene = parseVrmlFile(l.jail + "/main.wrl", o, sink);
  auto got = fetchAudioClip(*scene->root.rootNodes()[0]->child("source"), *a.resolver, sink);
  ASSERT_TRUE(got.has_value()) << sink.formatAll();
  EXPECT_EQ(got->bytes, "RIFF inside");
  EXPECT_EQ(got->ref.name, l.jail + "/inside.wav");
  EXPECT_TRUE(sink.diagnostics().empty()) << sink.formatAll();
}

TEST(Confinement, AnimationInclude) {
  // The included file would be a syntax error if it were read.
  Layout l = makeLayout("confine_include", {{".script", "SECRET !!!\n"}});
  for (const std::string& url : l.escapes(".script")) {
    std::string text = "group g alpha 1\ninclude \"" + url + "\"\n";
    Audited a(l.jail);
    DiagnosticSink sink;
    anim::parseScript(text, l.jail + "/main.script", sink, anim::resolverIncludeReader(a.resolver));
    expectOneOutsideError(sink, {l.jail + "/main.script", 2, columnOf(text, 2, "\"")}, url);
    EXPECT_TRUE(a.opened->empty()) << url;
  }
  // An include inside the root is read.
  test::writeText(l.jail + "/inside.script", "group h alpha 1\n");
  Audited a(l.jail);
  DiagnosticSink sink;
  anim::ScriptDesc d = anim::parseScript("include inside.script\n", l.jail + "/main.script", sink,
                                         anim::resolverIncludeReader(a.resolver));
  EXPECT_FALSE(sink.hasErrors()) << sink.formatAll();
  EXPECT_EQ(*a.opened, std::vector<std::string>{l.jail + "/inside.script"});
}

TEST(Confinement, LinkInsideTheRootIsFollowed) {
  std::string dir = fs::weakly_canonical(test::tempDir("confine_link_in")).string();
  fs::create_directories(dir + "/jail/lib");
  test::writeText(dir + "/jail/lib/p.wrl", "#VRML V2.0 utf8\nPROTO P [] { Group {} }\n");
  fs::create_symlink("lib/p.wrl", dir + "/jail/alias.wrl");
  test::writeText(dir + "/jail/main.wrl", "#VRML V2.0 utf8\nEXTERNPROTO P [] \"alias.wrl#P\"\nP {}\n");
  Audited a(dir + "/jail");
  ParseOptions o;
  o.resolver = a.resolver;
  DiagnosticSink sink;
  auto scene = parseVrmlFile(dir + "/jail/main.wrl", o, sink);
  EXPECT_TRUE(sink.diagnostics().empty()) << sink.formatAll();
  // What is opened is the link's target (the canonical path the root was checked on).
  EXPECT_EQ(a.opened->back(), dir + "/jail/lib/p.wrl");
}

// ------------------------------------------------------------------ only regular files

TEST(RegularFilesOnly, FifoDeviceAndDirectoryUrlsAreRefusedWithoutBlocking) {
  std::string dir = fs::weakly_canonical(test::tempDir("regular_only")).string();
  ASSERT_EQ(::mkfifo((dir + "/pipe.wrl").c_str(), 0600), 0);
  fs::create_directories(dir + "/sub.wrl");
  struct Case {
    std::string url, kind;
  };
  for (const Case& c : {Case{"pipe.wrl", "a FIFO"}, Case{"/dev/zero", "a character device"},
                        Case{"/dev/tty", "a character device"}, Case{"sub.wrl", "a directory"}}) {
    if (c.url == "/dev/tty" && !fs::exists("/dev/tty")) continue;
    // EXTERNPROTO is read by default: before the fix, plain `check` hung here on the FIFO.
    std::string text = "#VRML V2.0 utf8\nEXTERNPROTO S [] \"" + c.url + "\"\nInline { url \"" + c.url + "\" }\n";
    test::writeText(dir + "/main.wrl", text);
    ParseOptions o;
    o.load_inlines = true;
    DiagnosticSink sink;
    auto scene = parseVrmlFile(dir + "/main.wrl", o, sink);
    ASSERT_EQ(sink.errorCount(), 2u) << c.url << "\n" << sink.formatAll();
    const auto& d = sink.diagnostics();
    EXPECT_EQ(d[0].loc.line, 2u);
    EXPECT_EQ(d[0].loc.col, columnOf(text, 2, "\""));
    EXPECT_EQ(d[0].message, "url '" + c.url + "' of EXTERNPROTO S is " + c.kind + ", not a regular file");
    EXPECT_EQ(d[1].loc.line, 3u);
    EXPECT_EQ(d[1].loc.col, columnOf(text, 3, "url"));
    EXPECT_EQ(d[1].message, "Inline url '" + c.url + "' is " + c.kind + ", not a regular file");
  }
  // Straight at the resolver, for each kind of reader.
  FileResolver r;
  for (ResourceKind k : {ResourceKind::kTexture, ResourceKind::kAudio, ResourceKind::kInclude}) {
    Result<Resource> got = r.fetch({dir + "/pipe.wrl", "", k});
    EXPECT_EQ(got.code(), ErrorCode::kNotRegularFile);
    EXPECT_EQ(r.fetch({"/dev/zero", "", k}).code(), ErrorCode::kNotRegularFile);
  }
}

TEST(RegularFilesOnly, AFileSwappedForAFifoAfterLocateIsRefusedAtRead) {
  std::string dir = fs::weakly_canonical(test::tempDir("regular_swap")).string();
  test::writeText(dir + "/t.png", "x");
  FileResolver r;
  Result<ResourceRef> ref = r.locate({"t.png", dir, ResourceKind::kTexture});
  ASSERT_TRUE(ref.ok()) << ref.error();
  fs::remove(dir + "/t.png");
  ASSERT_EQ(::mkfifo((dir + "/t.png").c_str(), 0600), 0);
  Result<std::string> got = r.read(*ref);
  EXPECT_EQ(got.code(), ErrorCode::kNotRegularFile) << got.error();
}

// ------------------------------------------------------------------ the cap before reading

TEST(SizeCap, AppliedBeforeReading) {
  std::string dir = fs::weakly_canonical(test::tempDir("size_cap")).string();
  // A sparse file of 4 GiB: reading it would take seconds and 4 GiB of memory; its size alone
  // must refuse it. Unit: bytes.
  const std::uintmax_t kSparse = std::uintmax_t{4} << 30;
  {
    test::writeText(dir + "/huge.png", "");
    fs::resize_file(dir + "/huge.png", kSparse);
  }
  Audited a(dir, 1 << 20);
  Result<ResourceRef> ref = a.resolver->locate({"huge.png", dir, ResourceKind::kTexture});
  ASSERT_FALSE(ref.ok());
  EXPECT_EQ(ref.code(), ErrorCode::kTooLarge);
  EXPECT_EQ(ref.error(), "is larger than 1048576 bytes (the input size cap)");
  EXPECT_TRUE(a.opened->empty());  // not even opened
  // The reader's own cap applies with the resolver's: the smaller wins.
  test::writeText(dir + "/small.png", std::string(3000, 'x'));
  EXPECT_TRUE(a.resolver->fetch({"small.png", dir, ResourceKind::kTexture}).ok());
  ResourceRequest req{"small.png", dir, ResourceKind::kTexture};
  req.max_bytes = 2999;
  EXPECT_EQ(a.resolver->fetch(req).code(), ErrorCode::kTooLarge);
  // Named by the user, /dev/zero may be read (a device the user chose), but only to the cap.
  ResourceRequest user{"/dev/zero", "", ResourceKind::kScene, /*named_by_user=*/true};
  user.max_bytes = 100000;
  Result<Resource> zero = a.resolver->fetch(user);
  EXPECT_EQ(zero.code(), ErrorCode::kTooLarge);
}

TEST(SizeCap, GzipInflationIsCapped) {
  std::string dir = fs::weakly_canonical(test::tempDir("size_cap_gz")).string();
  test::writeText(dir + "/bomb.wrl", gzipCompress(std::string(200000, ' ')));
  ParseOptions o;
  o.max_input_bytes = 100000;
  test::writeText(dir + "/main.wrl", "#VRML V2.0 utf8\nEXTERNPROTO S [] \"bomb.wrl\"\n");
  DiagnosticSink sink;
  auto scene = parseVrmlFile(dir + "/main.wrl", o, sink);
  ASSERT_EQ(sink.errorCount(), 1u) << sink.formatAll();
  EXPECT_THAT(sink.diagnostics()[0].message, HasSubstr("gzip data inflates to more than 100000 bytes"));
}

// ------------------------------------------------------------------ the in-memory resolver

TEST(MemoryResolver, ServesUrlsLikeAFileSystemWithoutTouchingOne) {
  ResolverOptions ro;
  ro.root = "site";
  auto mem = std::make_shared<MemoryResolver>(ro);
  mem->add("site/lib/parts.wrl", "#VRML V2.0 utf8\nPROTO Ball [] { Shape { geometry Sphere {} } }\n");
  mem->add("site/part.wrl.gz", gzipCompress("#VRML V2.0 utf8\nShape { geometry Box {} }\n"));
  mem->add("secret.wrl", "#VRML V2.0 utf8\nPROTO Ball [] { Group {} }\n");
  ParseOptions o;
  o.resolver = mem;
  o.load_inlines = true;
  std::string text =
      "#VRML V2.0 utf8\nEXTERNPROTO Ball [] \"lib/../lib/parts.wrl#Ball\"\nInline { url \"part.wrl.gz\" }\nBall {}\n"
      "EXTERNPROTO Out [] \"../secret.wrl#Ball\"\n";
  DiagnosticSink sink;
  auto scene = parseVrml(text, "site/main.wrl", o, sink);
  ASSERT_EQ(sink.errorCount(), 1u) << sink.formatAll();
  EXPECT_EQ(sink.diagnostics()[0].loc.line, 5u);
  EXPECT_EQ(sink.diagnostics()[0].message,
            "url '../secret.wrl#Ball' of EXTERNPROTO Out resolves outside the --root directory site");
  ASSERT_NE(scene->root.statements[0].proto->resolved, nullptr);
  ASSERT_EQ(scene->inlined.size(), 1u);
  EXPECT_EQ(scene->inlined[0].second->root.rootNodes().size(), 1u);
  EXPECT_EQ(mem->reads(), 2u);  // parts.wrl and part.wrl.gz; never secret.wrl
}

TEST(MemoryResolver, WithoutAResolverTheParserReadsNothing) {
  std::string dir = fs::weakly_canonical(test::tempDir("no_resolver")).string();
  test::writeText(dir + "/p.wrl", "#VRML V2.0 utf8\nPROTO P [] { Group {} }\n");
  ParseOptions o;
  o.load_inlines = true;
  DiagnosticSink sink;
  auto scene = parseVrml("#VRML V2.0 utf8\nEXTERNPROTO P [] \"p.wrl\"\nInline { url \"p.wrl\" }\n", dir + "/main.wrl", o,
                         sink);
  EXPECT_EQ(scene->root.statements[0].proto->resolved, nullptr);
  EXPECT_TRUE(scene->externals.empty());
  EXPECT_FALSE(sink.hasErrors());
}

}  // namespace
}  // namespace iface
