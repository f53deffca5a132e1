// Scene scripts (paper 5): the grammar, includes, and every diagnostic's exact position.
#include "parsers/anim/script_parser.h"

#include <gtest/gtest.h>

#include <map>

#include "iface/anim/script.h"
#include "unit/anim/helpers.h"

namespace iface::anim {
namespace {

using test::errors;
using ::testing::ElementsAre;

const std::vector<std::string> kBle = {"a", "b"};
constexpr const char* kActions =
    "Action Hold 1 inf 2\na 0 0 inf 0 constant 1\n"
    "Action Short 0 1 1\nb 0 0 inf 0 constant 1\n";

class ScriptTest : public ::testing::Test {
 protected:
  ScriptTest() : lib_(test::makeLibrary(kBle, "", kActions)) {}

  IncludeReader reader() {
    return [this](const std::string& path, const std::string&) -> Result<IncludedFile> {
      auto it = files_.find(path);
      if (it == files_.end()) return Result<IncludedFile>::failure("no such file");
      return IncludedFile{path, it->second};
    };
  }
  std::optional<Script> compile(const std::string& text) {
    sink_.clear();
    return loadScript(text, "main.script", *lib_, sink_, reader());
  }
  std::vector<std::string> errorsOf(const std::string& text) {
    compile(text);
    return errors(sink_);
  }

  std::shared_ptr<ActionLibrary> lib_;
  std::map<std::string, std::string> files_;
  DiagnosticSink sink_;
};

TEST_F(ScriptTest, EveryStatement) {
  DiagnosticSink sink;
  ScriptDesc d = parseScript(
      "# a scene\n"
      "group eyes alpha 0.5\n"
      "group lips alpha 0\n"
      "seed 42\n"
      "end 30\n"
      "at 0 start Short in eyes loop speed 2\n"
      "at 1.5 stop Hold\n"
      "at +1 alpha lips 0.25 over 2     # 2.5\n"
      "at +0.5 order lips eyes          # 3\n"
      "\n"
      "at 4 speed Hold 0.5\n",
      "main.script", sink);
  EXPECT_EQ(sink.formatAll(), "");
  ASSERT_EQ(d.groups.size(), 2u);
  EXPECT_EQ(d.groups[0].name, "eyes");
  EXPECT_EQ(d.groups[0].alpha, 0.5);
  EXPECT_EQ(d.seed, 42u);
  EXPECT_EQ(d.end, 30.0);
  ASSERT_EQ(d.commands.size(), 5u);
  EXPECT_EQ(d.commands[0].kind, CommandKind::kStart);
  EXPECT_EQ(d.commands[0].action, "Short");
  EXPECT_EQ(d.commands[0].group, "eyes");
  EXPECT_TRUE(d.commands[0].loop);
  EXPECT_EQ(d.commands[0].value, 2.0);
  EXPECT_EQ(d.commands[1].kind, CommandKind::kStop);
  EXPECT_EQ(d.commands[1].time, 1.5);
  EXPECT_EQ(d.commands[2].kind, CommandKind::kAlpha);
  EXPECT_EQ(d.commands[2].time, 2.5);
  EXPECT_EQ(d.commands[2].value, 0.25);
  EXPECT_EQ(d.commands[2].over, 2.0);
  EXPECT_EQ(d.commands[3].kind, CommandKind::kOrder);
  EXPECT_EQ(d.commands[3].time, 3.0);
  EXPECT_EQ(d.commands[3].groups, (std::vector<std::string>{"lips", "eyes"}));
  EXPECT_EQ(d.commands[4].kind, CommandKind::kSpeed);
  EXPECT_EQ(d.commands[4].value, 0.5);
  DiagnosticSink csink;
  auto s = compileScript(d, *lib_, csink);
  EXPECT_EQ(csink.formatAll(), "");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->commands[3].groups, (std::vector<std::uint32_t>{1, 0}));
}

TEST_F(ScriptTest, UnknownNames) {
  EXPECT_THAT(errorsOf("group g alpha 0\nat 1 start Shrt in g\n"),
              ElementsAre("2:12: error: unknown action 'Shrt' (did you mean 'Short'?)"));
  EXPECT_THAT(errorsOf("group g alpha 0\nat 1 start Short in h\n"),
              ElementsAre("2:21: error: unknown group 'h'; declare it with 'group h alpha A'"));
  EXPECT_THAT(errorsOf("group eyes alpha 0\nat 1 alpha eye 1\n"),
              ElementsAre("2:12: error: unknown group 'eye' (did you mean 'eyes'?); declare it with 'group eye alpha "
                          "A'"));
}

TEST_F(ScriptTest, ValueChecks) {
  EXPECT_THAT(errorsOf("group g alpha 1.5\n"),
              ElementsAre("1:15: error: alpha of group 'g' must be in [0, 1] (1 transparent, 0 opaque), found 1.5"));
  EXPECT_THAT(errorsOf("group g alpha 0\nat 1 alpha g 0.5 over -1\n"),
              ElementsAre("2:23: error: the duration after 'over' must be a finite number >= 0, found -1"));
  EXPECT_THAT(errorsOf("group g alpha 0\nat 1 alpha g 2\n"),
              ElementsAre("2:14: error: alpha must be in [0, 1] (1 transparent, 0 opaque), found 2"));
  EXPECT_THAT(errorsOf("group g alpha 0\nat 1 start Hold in g loop\n"),
              ElementsAre("2:12: error: 'loop' needs an action of finite, non-zero length; 'Hold' lasts inf s"));
  EXPECT_THAT(errorsOf("group g alpha 0\nat 1 order g g\n"),
              ElementsAre("2:14: error: group 'g' is listed twice in 'order'"));
  EXPECT_THAT(
      test::lines((compile("group g alpha 0\ngroup g alpha 0\n"), sink_)),
      ElementsAre("2:7: error: group 'g' is already declared", "1:7: note: the previous declaration of 'g' is here"));
}

TEST_F(ScriptTest, SyntaxErrorsOnePerBrokenLine) {
  EXPECT_THAT(errorsOf("at now stop Short\n"),
              ElementsAre("1:4: error: 'now' is only valid in live commands; a script's times count from its start"));
  EXPECT_THAT(errorsOf("group g alpha 0\nat 1 start Short g\n"),
              ElementsAre("2:18: error: expected 'in' after the action name (start ACTION in GROUP), found 'g'"));
  EXPECT_THAT(errorsOf("at -1 stop Short\n"),
              ElementsAre("1:4: error: a command's time must not be negative, found -1"));
  EXPECT_THAT(errorsOf("seed 1.5\n"),
              ElementsAre("1:6: error: expected an unsigned integer after 'seed', found '1.5'"));
  EXPECT_THAT(errorsOf("at 1 jump Short\n"),
              ElementsAre("1:6: error: unknown command 'jump': expected start, stop, alpha, order, speed or include"));
  // Several errors in one file, each line on its own.
  EXPECT_THAT(errorsOf("play 1\nat 1 stop Short now\ngroup g alpha\nat 2 stop Short\nat x stop Short\n"),
              ElementsAre("1:1: error: unknown statement 'play': expected 'group', 'at', 'seed', 'end' or 'include'",
                          "2:17: error: unexpected 'now' after the statement",
                          "3:14: error: expected the group's alpha (0 opaque to 1 transparent), found end of line",
                          "5:4: error: expected a time after 'at' (seconds, +seconds), found 'x'"));
}

TEST_F(ScriptTest, IncludeShiftsTimesAndMergesGroups) {
  files_["blink.script"] = "group eyes alpha 0\nat 1 start Short in eyes\nat +1 stop Short\nseed 9\n";
  auto s = compile("group eyes alpha 0.5\nat 10 include blink.script\ninclude blink.script\n");
  ASSERT_TRUE(s) << sink_.formatAll();
  EXPECT_THAT(test::lines(sink_),
              ElementsAre("1:7: warning: group 'eyes' is already declared with alpha 0.5 in main.script; this "
                          "declaration (alpha 0) is ignored",
                          "1:7: warning: group 'eyes' is already declared with alpha 0.5 in main.script; this "
                          "declaration (alpha 0) is ignored"));
  ASSERT_EQ(s->groups.size(), 1u);
  EXPECT_EQ(s->groups[0].alpha, 0.5);
  ASSERT_EQ(s->commands.size(), 4u);
  EXPECT_EQ(s->commands[0].time, 11.0);  // 10 + 1
  EXPECT_EQ(s->commands[1].time, 12.0);  // 10 + (1 + 1)
  EXPECT_EQ(s->commands[2].time, 1.0);   // include at 0
  EXPECT_EQ(s->commands[3].time, 2.0);
  EXPECT_FALSE(s->seed.has_value());  // an included file's seed is ignored
  EXPECT_EQ(s->commands[0].loc.file, internFileName("blink.script"));
}

TEST_F(ScriptTest, IncludeErrors) {
  EXPECT_THAT(errorsOf("include nothere.script\n"),
              ElementsAre("1:9: error: cannot include 'nothere.script': no such file"));
  files_["a.script"] = "include b.script\n";
  files_["b.script"] = "include a.script\n";
  EXPECT_THAT(errorsOf("include a.script\n"),
              ElementsAre("1:9: error: include cycle: 'a.script' is already being read"));
  DiagnosticSink sink;
  parseScript("include x\n", "main.script", sink);
  EXPECT_THAT(errors(sink), ElementsAre("1:9: error: 'include' is not available here (no file reader)"));
}

TEST_F(ScriptTest, NaturalDuration) {
  // Short (length 2) started at 1 -> 3; an alpha ramp at 2 over 4 -> 6; Hold (infinite) stopped at
  // 5 fades out for 2 s -> 7.
  files_.clear();
  auto s =
      compile("group g alpha 0\nat 1 start Short in g\nat 2 alpha g 1 over 4\nat 0 start Hold in g\nat 5 stop Hold\n");
  ASSERT_TRUE(s);
  EXPECT_EQ(naturalDuration(*s, *lib_), 7.0);
  auto fast = compile("group g alpha 0\nat 1 start Short in g speed 4\n");
  EXPECT_EQ(naturalDuration(*fast, *lib_), 1.5);  // 1 + 2 / 4
  auto fixed = compile("end 12\ngroup g alpha 0\nat 1 start Short in g\n");
  EXPECT_EQ(naturalDuration(*fixed, *lib_), 12.0);
}

}  // namespace
}  // namespace iface::anim
