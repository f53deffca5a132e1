// The action language (paper 4.1): syntax, every diagnostic with its exact line and column
// (counted by hand), recovery, and the paper's Sneeze as printed.
#include "parsers/anim/action_parser.h"

#include <gtest/gtest.h>

#include "unit/anim/helpers.h"

namespace iface::anim {
namespace {

using test::errors;
using ::testing::ElementsAre;

const std::vector<std::string> kBle = {"a", "b", "smile"};

struct Loaded {
  DiagnosticSink sink;
  std::shared_ptr<ActionLibrary> lib;
};
Loaded load(const std::string& text) {
  Loaded l;
  ExpressionTable table(kBle);
  l.lib = std::make_shared<ActionLibrary>(table);
  loadActions(text, "test.act", table, *l.lib, l.sink);
  return l;
}

TEST(ActionParser, TheSneezeAsPrintedInThePaper) {
  const char* sneeze =
      "Action Sneeze 0.1 9.6 0.3\n"
      "rotx 0 0 10 0 spline 0 0 3.5 1 4 -2 5 -2 7 0\n"
      "blink 3 0 2.5 2 constant 1\n"
      "Ahhh 0 3 0.5 0.5 constant 1 whistle 3.5 0.5 1 2 constant 1 roty 7 0.2 1 0.2 noise 0.3 1 rotz 7 0.2 1 0.2 "
      "noise 0.3 0.6\n";
  DiagnosticSink sink;
  auto actions = parseActions(sneeze, "sneeze.act", sink);
  EXPECT_EQ(sink.formatAll(), "");
  ASSERT_EQ(actions.size(), 1u);
  const ActionDesc& a = actions[0];
  EXPECT_EQ(a.name, "Sneeze");
  EXPECT_EQ(a.fade_in, 0.1);
  EXPECT_EQ(a.hold, 9.6);
  EXPECT_EQ(a.fade_out, 0.3);
  ASSERT_EQ(a.entries.size(), 6u);
  const char* names[] = {"rotx", "blink", "Ahhh", "whistle", "roty", "rotz"};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(a.entries[static_cast<std::size_t>(i)].expression, names[i]);
  EXPECT_EQ(a.entries[0].curve.kind, CurveKind::kSpline);
  EXPECT_EQ(a.entries[0].curve.params, (std::vector<double>{0, 0, 3.5, 1, 4, -2, 5, -2, 7, 0}));
  EXPECT_EQ(a.entries[1].envelope.start, 3.0);
  EXPECT_EQ(a.entries[1].envelope.fade_out, 2.0);
  EXPECT_EQ(a.entries[3].envelope.start, 3.5);
  EXPECT_EQ(a.entries[3].envelope.fade_in, 0.5);
  EXPECT_EQ(a.entries[3].envelope.hold, 1.0);
  EXPECT_EQ(a.entries[3].envelope.fade_out, 2.0);
  EXPECT_EQ(a.entries[5].curve.kind, CurveKind::kNoise);
  EXPECT_EQ(a.entries[5].curve.params, (std::vector<double>{0.3, 0.6}));
  // Positions: the fourth line's second entry starts at column 29.
  EXPECT_EQ(a.entries[3].loc.line, 4u);
  EXPECT_EQ(a.entries[3].loc.col, 29u);
}

TEST(ActionParser, SeveralActionsCommentsAndSharedLines) {
  auto l = load(
      "# two actions\n"
      "Action A 0 1 0 a 0 0 1 0 constant 1 Action B 0 2 0  # B follows on the same line\n"
      "  b 0 0 1 0 sine 1 2 b 0 0 1 0 cosine 1 2 0.5 0.1\n");
  EXPECT_EQ(l.sink.formatAll(), "");
  ASSERT_EQ(l.lib->size(), 2u);
  EXPECT_EQ((*l.lib)[0].entries().size(), 1u);
  EXPECT_EQ((*l.lib)[1].entries().size(), 2u);
  EXPECT_EQ((*l.lib)[1].entries()[1].curve.kind(), CurveKind::kCosine);
}

TEST(ActionParser, InfiniteDurations) {
  auto l = load("Action A 0 inf 0\na 0 0 inf 0 constant 1\n");
  EXPECT_EQ(l.sink.formatAll(), "");
  ASSERT_EQ(l.lib->size(), 1u);
  EXPECT_EQ((*l.lib)[0].length(), kForever);
  EXPECT_EQ((*l.lib)[0].entries()[0].envelope.hold, kForever);
}

TEST(ActionParser, UnknownExpressionWithSuggestion) {
  EXPECT_THAT(errors(load("Action A 0 1 0\nsmil 0 0 1 0 constant 1\n").sink),
              ElementsAre("2:1: error: unknown expression 'smil': not a BLE expression of the rig nor a named "
                          "expression (did you mean 'smile'?)"));
}

TEST(ActionParser, NamesAreCaseSensitive) {
  EXPECT_THAT(errors(load("Action A 0 1 0\nA 0 0 1 0 constant 1\n").sink),
              ElementsAre("2:1: error: unknown expression 'A': not a BLE expression of the rig nor a named "
                          "expression"));
}

TEST(ActionParser, WrongParameterCount) {
  //                          col: 1 3 5 7 9 11
  EXPECT_THAT(errors(load("Action A 0 1 0\na 0 0 1 0 constant 1 2\n").sink),
              ElementsAre("2:11: error: curve 'constant' takes 1 parameter (value), found 2 parameters"));
  EXPECT_THAT(errors(load("Action A 0 1 0\na 0 0 1 0 spline 0 0 1\n").sink),
              ElementsAre("2:11: error: curve 'spline' takes (time value) pairs, found 3 numbers"));
  EXPECT_THAT(errors(load("Action A 0 1 0\na 0 0 1 0 noise 1\n").sink),
              ElementsAre("2:11: error: curve 'noise' takes 2 parameters (frequency amplitude), found 1 parameter"));
}

TEST(ActionParser, NegativeAndInfiniteDurations) {
  EXPECT_THAT(errors(load("Action A 0 -1 0\n").sink),
              ElementsAre("1:12: error: negative duration -1 for Tdur of action 'A'"));
  EXPECT_THAT(errors(load("Action A 0 1 0\na -1 0 1 0 constant 1\n").sink),
              ElementsAre("2:3: error: negative duration -1 for Tst of entry 'a'"));
  EXPECT_THAT(errors(load("Action B inf 1 0\n").sink),
              ElementsAre("1:10: error: Tin of action 'B' must be finite (only Tdur may be 'inf')"));
  EXPECT_THAT(errors(load("Action A 0 1 0\na 0 0 1 inf constant 1\n").sink),
              ElementsAre("2:9: error: Tout of entry 'a' must be finite (only Tdur may be 'inf')"));
  EXPECT_THAT(errors(load("Action A 0 1 0\na 0 0 1 0 constant inf\n").sink),
              ElementsAre("2:20: error: curve parameters must be finite; 'inf' is only for durations"));
}

TEST(ActionParser, SeveralErrorsInOneFile) {
  auto l = load(
      "Action A 0 1 0\n"
      "a 0 0 1 0 constant 1 2\n"
      "b 0 0 1 0 splin 0 0 1 1\n"
      "zz 0 0 1 0 constant 1\n"
      "a 0 0 1 0 linear 0 0 2 1 1 2\n"
      "smile 0 0 1 0 constant 0.5\n");
  // Syntax errors come first (parser), then the checks of values and names (compiler).
  EXPECT_THAT(errors(l.sink),
              ElementsAre("3:11: error: unknown curve 'splin' (did you mean 'spline'?); the curves are constant, "
                          "linear, spline, sine, cosine, impulse, noise",
                          "2:11: error: curve 'constant' takes 1 parameter (value), found 2 parameters",
                          "4:1: error: unknown expression 'zz': not a BLE expression of the rig nor a named "
                          "expression",
                          "5:26: error: key time 1 of curve 'linear' is not after the previous key time 2"));
  EXPECT_EQ(l.lib->size(), 0u);  // the action had errors: left out
}

TEST(ActionParser, MissingTimesRecoverAtTheNextEntry) {
  auto l = load("Action A 0 1 0\na 0 0 constant 1\nb 0 0 1 0 constant 1\nsmile 0 0 1\n");
  EXPECT_THAT(errors(l.sink),
              ElementsAre("2:7: error: expected Tdur of entry 'a' (a duration in seconds or 'inf'), found 'constant'",
                          "5:1: error: expected Tout of entry 'smile' (a duration in seconds or 'inf'), found end "
                          "of file"));
}

TEST(ActionParser, MissingCurveName) {
  EXPECT_THAT(errors(load("Action A 0 1 0\na 0 0 1 0 1 2\n").sink),
              ElementsAre("2:11: error: expected a curve name after the times of entry 'a', found '1'"));
}

TEST(ActionParser, EntryOutsideAnAction) {
  EXPECT_THAT(errors(load("a 0 0 1 0 constant 1\nAction A 0 1 0\n").sink),
              ElementsAre("1:1: error: entry 'a' is outside an action: expected 'Action NAME Tin Tdur Tout' first"));
}

TEST(ActionParser, MissingActionName) {
  EXPECT_THAT(errors(load("Action 0 1 0\nAction B 0 1 0\nb 0 0 1 0 constant 1\n").sink),
              ElementsAre("1:8: error: expected an action name after 'Action', found '0'"));
}

TEST(ActionParser, MalformedNumbersAndStrayCharacters) {
  EXPECT_THAT(errors(load("Action A 0 1 0\na 0 0 1x 0 constant 1\n").sink),
              ElementsAre("2:7: error: malformed number '1x'"));
  EXPECT_THAT(errors(load("Action A 0 1 0\n[ a 0 0 1 0 constant 1\n").sink),
              ElementsAre("2:1: error: expected an expression name or 'Action', found '['"));
  EXPECT_THAT(errors(load("Action A 0 1 0\na 0 0 1 0 constant 1 ; b 0 0 1 0 constant 1\n").sink),
              ElementsAre("2:22: error: unexpected character ';'"));
}

TEST(ActionParser, ColumnsCountCodePoints) {
  // "é" is two bytes, one column: the unknown name after it is at column 3.
  auto l = load("Action A 0 1 0\n# é\né 0 0 1 0 constant 1\n");
  EXPECT_THAT(errors(l.sink), ElementsAre("3:1: error: unknown expression 'é': not a BLE expression of the rig nor a "
                                          "named expression"));
  EXPECT_THAT(errors(load("Action A 0 1 0\n\t\xC3\xA9\xC3\xA9\xC3\xA9 0 0 1 0 constant 1 2\n").sink),
              ::testing::Contains("2:14: error: curve 'constant' takes 1 parameter (value), found 2 parameters"));
}

TEST(ActionParser, DuplicateActions) {
  EXPECT_THAT(test::lines(load("Action A 0 1 0\nAction A 0 1 0\n").sink),
              ElementsAre("1:8: warning: action 'A' has no entries", "2:8: error: action 'A' is already defined",
                          "1:8: note: the previous definition of 'A' is here"));
}

}  // namespace
}  // namespace iface::anim
