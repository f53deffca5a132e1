// Live commands: the script syntax one line at a time, `now` and `+T` relative to the runtime's
// time, diagnostics numbered by input line.
#include "parsers/anim/live.h"

#include <gtest/gtest.h>

#include "unit/anim/helpers.h"

namespace iface::anim {
namespace {

using test::kTol;
using test::weightOf;

const std::vector<std::string> kBle = {"a", "b"};
constexpr const char* kActions =
    "Action Hold 1 inf 2\na 0 0 inf 0 constant 1\n"
    "Action Short 0 1 1\nb 0 0 inf 0 constant 1\n";

TEST(Live, CommandsNowRelativeAndAbsolute) {
  auto lib = test::makeLibrary(kBle, "", kActions);
  Runtime rt(lib);
  LiveInput in(rt);
  DiagnosticSink sink;
  EXPECT_TRUE(in.line("group g alpha 0", sink));
  EXPECT_TRUE(in.line("start Hold in g", sink));  // now = 0
  rt.advanceTo(0.5);
  EXPECT_NEAR(weightOf(rt, "a"), 0.5, kTol);
  EXPECT_TRUE(in.line("at now stop Hold", sink));  // at 0.5, level 0.5
  rt.advanceTo(1.5);
  EXPECT_NEAR(weightOf(rt, "a"), 0.25, kTol);  // 0.5 * (1 - 1 / 2)
  EXPECT_TRUE(in.line("at +1 start Short in g   # at 2.5", sink));
  EXPECT_TRUE(in.line("at 10 start Short in g", sink));  // absolute: 10 s after the start
  rt.advanceTo(2.4);
  EXPECT_EQ(weightOf(rt, "b"), 0.0f);
  rt.advanceTo(2.5);
  EXPECT_NEAR(weightOf(rt, "b"), 1.0, kTol);
  rt.advanceTo(9.9);
  EXPECT_EQ(weightOf(rt, "b"), 0.0f);
  rt.advanceTo(10.0);
  EXPECT_NEAR(weightOf(rt, "b"), 1.0, kTol);
  EXPECT_TRUE(in.line("", sink));  // empty lines and comments are fine
  EXPECT_TRUE(in.line("# nothing", sink));
  EXPECT_EQ(sink.formatAll(), "");
}

TEST(Live, ErrorsAreNumberedByLineAndScheduleNothing) {
  auto lib = test::makeLibrary(kBle, "", kActions);
  Runtime rt(lib);
  LiveInput in(rt);
  DiagnosticSink sink;
  EXPECT_TRUE(in.line("group g alpha 0", sink));
  EXPECT_FALSE(in.line("start Hold in nowhere", sink));
  EXPECT_FALSE(in.line("stop Nope", sink));
  EXPECT_FALSE(in.line("seed 3", sink));
  EXPECT_TRUE(in.line("group g alpha 0.5", sink));  // exists: a warning, alpha unchanged
  EXPECT_EQ(rt.pendingCommands(), 0u);
  std::vector<std::string> got;
  for (const Diagnostic& d : sink.diagnostics()) got.push_back(formatDiagnostic(d));
  EXPECT_THAT(got, ::testing::ElementsAre(
                       "<stdin>:2:15: error: unknown group 'nowhere'; declare it with 'group nowhere alpha A'",
                       "<stdin>:3:6: error: unknown action 'Nope'",
                       "<stdin>:4:1: error: 'seed' is only valid in a script, not in live commands",
                       "<stdin>:5:7: warning: group 'g' exists already (alpha 0); use 'alpha g A' to change its "
                       "alpha"));
  EXPECT_EQ(rt.groupAlpha(0), 0.0);
}

TEST(Live, IncludeRunsABlockRelativeToNow) {
  auto lib = test::makeLibrary(kBle, "", kActions);
  Runtime rt(lib);
  IncludeReader reader = [](const std::string& path, const std::string&) -> Result<IncludedFile> {
    if (path != "blocks/greet.script") return Result<IncludedFile>::failure("no such file");
    return IncludedFile{path, "group g alpha 0\nat 1 start Short in g\n"};
  };
  LiveInput in(rt, "<stdin>", reader);
  DiagnosticSink sink;
  rt.advanceTo(5.0);
  EXPECT_TRUE(in.line("at now include \"blocks/greet.script\"", sink)) << sink.formatAll();
  rt.advanceTo(5.9);
  EXPECT_EQ(weightOf(rt, "b"), 0.0f);
  rt.advanceTo(6.0);  // now (5) + 1
  EXPECT_NEAR(weightOf(rt, "b"), 1.0, kTol);
  EXPECT_FALSE(in.line("include nothere", sink));
  EXPECT_THAT(test::errors(sink), ::testing::ElementsAre("2:9: error: cannot include 'nothere': no such file"));
}

}  // namespace
}  // namespace iface::anim
