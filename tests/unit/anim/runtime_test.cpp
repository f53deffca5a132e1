// The runtime: interruption (paper 4.1: "When an action is interrupted, it automatically starts to
// fade out, unless ... the action is already in this state"), groups in order with alphas that
// change over time (4.2, 4.3), transparency to undriven expressions, loops, speed. Values by hand.
#include <gtest/gtest.h>

#include "unit/anim/helpers.h"

namespace iface::anim {
namespace {

using test::kTol;
using test::weightOf;

const std::vector<std::string> kBle = {"a", "b", "c"};

constexpr const char* kActions = R"(
Action Hold 1 inf 2        # fade in 1 s, forever, fade out 2 s
a 0 0 inf 0 constant 1
Action Short 0 1 1         # on at once, 1 s, fade out 1 s
a 0 0 inf 0 constant 1
Action Pulse 0.5 0 0.5     # a 1 s tent
a 0 0 inf 0 constant 1
Action Both 0 inf 0        # a = 1, b = 1
a 0 0 inf 0 constant 1
b 0 0 inf 0 constant 1
Action Lips 0 inf 0        # a = 3 only ("lips": transparent to b)
a 0 0 inf 0 constant 3
Action LipsFade 1 inf 1
a 0 0 inf 0 constant 3
Action Neg 0 inf 0
a 0 0 inf 0 constant -2
)";

class RuntimeTest : public ::testing::Test {
 protected:
  RuntimeTest() : lib_(test::makeLibrary(kBle, "", kActions)) {}

  // A runtime playing `script` (text).
  Runtime play(const std::string& script) {
    DiagnosticSink sink;
    auto s = loadScript(script, "test.script", *lib_, sink);
    EXPECT_EQ(sink.formatAll(), "");
    Runtime rt(lib_);
    if (s) rt.load(*s);
    return rt;
  }
  float at(Runtime& rt, double t, const char* name = "a") {
    rt.advanceTo(t);
    return weightOf(rt, name);
  }

  std::shared_ptr<ActionLibrary> lib_;
};

TEST_F(RuntimeTest, StopDuringFadeInFadesOutFromTheCurrentLevel) {
  Runtime rt = play("group g alpha 0\nat 0 start Hold in g\nat 0.5 stop Hold\n");
  EXPECT_NEAR(at(rt, 0.25), 0.25, kTol);  // fade in: 0.25 / 1
  EXPECT_NEAR(at(rt, 0.5), 0.5, kTol);    // level 0.5 when stopped
  EXPECT_NEAR(at(rt, 1.5), 0.25, kTol);   // 0.5 * (1 - 1 / 2): Tout is 2 s
  EXPECT_NEAR(at(rt, 2.0), 0.125, kTol);  // 0.5 * (1 - 1.5 / 2)
  EXPECT_EQ(at(rt, 2.5), 0.0f);
  EXPECT_EQ(rt.activeInstances(), 0u);
}

TEST_F(RuntimeTest, CommandsTakeEffectAtTheirOwnTimeEvenBetweenFrames) {
  Runtime rt = play("group g alpha 0\nat 0 start Hold in g\nat 0.5 stop Hold\n");
  EXPECT_NEAR(at(rt, 1.5), 0.25, kTol);  // one big step: the stop still happened at 0.5
}

TEST_F(RuntimeTest, StopDuringHold) {
  Runtime rt = play("group g alpha 0\nat 0 start Hold in g\nat 5 stop Hold\n");
  EXPECT_NEAR(at(rt, 4.0), 1.0, kTol);
  EXPECT_NEAR(at(rt, 5.0), 1.0, kTol);   // the fade out starts from 1
  EXPECT_NEAR(at(rt, 6.0), 0.5, kTol);   // 1 - 1 / 2
  EXPECT_NEAR(at(rt, 6.5), 0.25, kTol);  // 1 - 1.5 / 2
  EXPECT_EQ(at(rt, 7.0), 0.0f);
}

TEST_F(RuntimeTest, StopDuringTheFadeOutLetsItContinue) {
  // Short fades out by itself from 1 s to 2 s. A stop at 1.5 (level 0.5) changes nothing: at 1.75
  // the level is 1 - 0.75 / 1 = 0.25 (a new fade from 0.5 over Tout would give 0.375).
  Runtime rt = play("group g alpha 0\nat 0 start Short in g\nat 1.5 stop Short\n");
  EXPECT_NEAR(at(rt, 1.5), 0.5, kTol);
  EXPECT_NEAR(at(rt, 1.75), 0.25, kTol);
  EXPECT_EQ(at(rt, 2.0), 0.0f);
}

TEST_F(RuntimeTest, SecondStopIsIgnored) {
  Runtime rt = play("group g alpha 0\nat 0 start Hold in g\nat 5 stop Hold\nat 6 stop Hold\n");
  EXPECT_NEAR(at(rt, 6.5), 0.25, kTol);  // still the fade started at 5: 1 - 1.5 / 2
}

TEST_F(RuntimeTest, StopAtTheStartEndsAtOnce) {
  Runtime rt = play("group g alpha 0\nat 0 start Hold in g\nat 0 stop Hold\n");
  EXPECT_EQ(at(rt, 0.0), 0.0f);
  EXPECT_EQ(rt.activeInstances(), 0u);
}

TEST_F(RuntimeTest, NaturalEndRemovesTheInstance) {
  Runtime rt = play("group g alpha 0\nat 0 start Short in g\n");
  EXPECT_NEAR(at(rt, 0.5), 1.0, kTol);
  EXPECT_EQ(rt.activeInstances(), 1u);
  EXPECT_EQ(at(rt, 2.0), 0.0f);
  EXPECT_EQ(rt.activeInstances(), 0u);
}

TEST_F(RuntimeTest, RestartingAPlayingActionCrossFades) {
  // The old instance is interrupted at level 1 (fade out over 2 s), the new one fades in over 1 s;
  // in one group their weights add: at 5.5, 0.75 + 0.5.
  Runtime rt = play("group g alpha 0\nat 0 start Hold in g\nat 5 start Hold in g\n");
  EXPECT_NEAR(at(rt, 5.5), 1.25, kTol);
  EXPECT_EQ(rt.activeInstances(), 2u);
  EXPECT_NEAR(at(rt, 7.0), 1.0, kTol);  // the old one is gone, the new one is on
  EXPECT_EQ(rt.activeInstances(), 1u);
}

TEST_F(RuntimeTest, SpeedScalesTheActionClock) {
  Runtime rt = play("group g alpha 0\nat 0 start Short in g speed 2\n");
  EXPECT_NEAR(at(rt, 0.4), 1.0, kTol);   // clock 0.8: hold
  EXPECT_NEAR(at(rt, 0.75), 0.5, kTol);  // clock 1.5: half way through the fade out
  EXPECT_EQ(at(rt, 1.0), 0.0f);          // clock 2
  Runtime rt2 = play("group g alpha 0\nat 0 start Hold in g\nat 0.25 speed Hold 2\n");
  EXPECT_NEAR(at(rt2, 0.5), 0.75, kTol);  // clock 0.25 + 0.25 * 2
}

TEST_F(RuntimeTest, LoopRestartsUntilStopped) {
  Runtime rt = play("group g alpha 0\nat 0 start Pulse in g loop\nat 3.25 stop Pulse\n");
  EXPECT_NEAR(at(rt, 0.25), 0.5, kTol);  // fade in 0.25 / 0.5
  EXPECT_NEAR(at(rt, 0.5), 1.0, kTol);
  EXPECT_NEAR(at(rt, 1.25), 0.5, kTol);  // second round, clock 0.25
  EXPECT_NEAR(at(rt, 2.75), 0.5, kTol);  // third round, clock 0.75: 1 - 0.25 / 0.5
  EXPECT_NEAR(at(rt, 3.25), 0.5, kTol);  // stopped at clock 0.25, level 0.5
  EXPECT_NEAR(at(rt, 3.5), 0.25, kTol);  // 0.5 * (1 - 0.25 / 0.5)
  EXPECT_EQ(at(rt, 3.75), 0.0f);
  EXPECT_EQ(at(rt, 4.25), 0.0f);  // no new round
  EXPECT_EQ(rt.activeInstances(), 0u);
}

TEST_F(RuntimeTest, AlphaRampOverTime) {
  Runtime rt = play("group g alpha 0\nat 0 start Both in g\nat 2 alpha g 1 over 2\n");
  EXPECT_NEAR(at(rt, 1.0), 1.0, kTol);
  EXPECT_NEAR(at(rt, 3.0), 0.5, kTol);   // alpha 0.5: 0 * (1 - 0.5) + 1 * 0.5
  EXPECT_NEAR(at(rt, 3.5), 0.25, kTol);  // alpha 0.75
  EXPECT_EQ(at(rt, 4.0), 0.0f);          // transparent
  EXPECT_EQ(at(rt, 9.0), 0.0f);
}

TEST_F(RuntimeTest, CommandsAtTheSameTimeApplyInFileOrder) {
  Runtime rt = play("group g alpha 0\nat 0 start Both in g\nat 1 alpha g 0.5\nat 1 alpha g 0.75\n");
  EXPECT_NEAR(at(rt, 1.0), 0.25, kTol);  // alpha 0.75 won: 1 * (1 - 0.75)
}

TEST_F(RuntimeTest, AnActionIsTransparentToExpressionsItDoesNotDrive) {
  Runtime rt = play("group low alpha 0\ngroup high alpha 0\nat 0 start Both in low\nat 0 start Lips in high\n");
  rt.advanceTo(1.0);
  EXPECT_NEAR(weightOf(rt, "a"), 3.0, kTol);  // high is opaque on a
  EXPECT_NEAR(weightOf(rt, "b"), 1.0, kTol);  // ... and does not touch b (the literal formula would give 0)
  EXPECT_EQ(weightOf(rt, "c"), 0.0f);
}

TEST_F(RuntimeTest, AFadingActionIsProportionallyTransparent) {
  // LipsFade at level 0.5 over Both: a = 1 * (1 - 0.5) + 3 * 0.5 = 2, half way from 1 to 3.
  Runtime rt = play("group low alpha 0\ngroup high alpha 0\nat 0 start Both in low\nat 0 start LipsFade in high\n");
  EXPECT_NEAR(at(rt, 0.25), 1.5, kTol);  // level 0.25: 1 * 0.75 + 3 * 0.25
  EXPECT_NEAR(at(rt, 0.5), 2.0, kTol);
  EXPECT_NEAR(at(rt, 1.0), 3.0, kTol);
  EXPECT_NEAR(weightOf(rt, "b"), 1.0, kTol);
}

TEST_F(RuntimeTest, TwoGroupsOrderSwappedWhilePlaying) {
  // low (alpha 0.5): a = 1, b = 1; high (alpha 0.25): a = 3.
  //   low, high: a = (0 * 0.5 + 1 * 0.5) * 0.25 + 3 * 0.75 = 2.375;  b = 0.5
  //   high, low: a = (0 * 0.25 + 3 * 0.75) * 0.5 + 1 * 0.5 = 1.625;  b = 0.5
  Runtime rt = play(
      "group low alpha 0.5\ngroup high alpha 0.25\nat 0 start Both in low\nat 0 start Lips in high\n"
      "at 2 order high low\n");
  EXPECT_NEAR(at(rt, 1.0), 2.375, kTol);
  EXPECT_NEAR(weightOf(rt, "b"), 0.5, kTol);
  EXPECT_NEAR(at(rt, 2.0), 1.625, kTol);
  EXPECT_NEAR(weightOf(rt, "b"), 0.5, kTol);
  EXPECT_EQ(std::vector<std::uint32_t>(rt.groupOrder().begin(), rt.groupOrder().end()),
            (std::vector<std::uint32_t>{1, 0}));
}

TEST_F(RuntimeTest, ThreeGroupsOrderSwappedWhilePlaying) {
  // low (0.5): a = 1, b = 1; mid (0.25): a = 3; top (0): a = -2.
  //   low, mid, top: top is opaque and last on a: -2; b = 0.5 (only low drives it)
  //   top, low, mid: -2;  -2 * 0.5 + 0.5 = -0.5;  -0.5 * 0.25 + 2.25 = 2.125
  //   mid, top, low: 2.25;  -2;  -2 * 0.5 + 0.5 = -0.5
  Runtime rt = play(
      "group low alpha 0.5\ngroup mid alpha 0.25\ngroup top alpha 0\n"
      "at 0 start Both in low\nat 0 start Lips in mid\nat 0 start Neg in top\n"
      "at 1 order top low mid\nat 2 order mid top low\n");
  EXPECT_NEAR(at(rt, 0.5), -2.0, kTol);
  EXPECT_NEAR(weightOf(rt, "b"), 0.5, kTol);
  EXPECT_NEAR(at(rt, 1.5), 2.125, kTol);
  EXPECT_NEAR(weightOf(rt, "b"), 0.5, kTol);
  EXPECT_NEAR(at(rt, 2.5), -0.5, kTol);
}

TEST_F(RuntimeTest, PartialOrderSwapsOnlyTheListedGroups) {
  Runtime rt = play("group g0 alpha 0\ngroup g1 alpha 0\ngroup g2 alpha 0\nat 1 order g2 g0\n");
  rt.advanceTo(1.0);
  EXPECT_EQ(std::vector<std::uint32_t>(rt.groupOrder().begin(), rt.groupOrder().end()),
            (std::vector<std::uint32_t>{2, 1, 0}));
}

TEST_F(RuntimeTest, ImmediateApiAndCommandsInThePast) {
  Runtime rt(lib_);
  auto g = rt.declareGroup("g", 0.0);
  EXPECT_EQ(rt.declareGroup("g", 0.7), g);  // already there: unchanged
  EXPECT_EQ(rt.groupAlpha(g), 0.0);
  rt.advanceTo(10.0);
  rt.start(test::actionIndex(*lib_, "Hold"), g);  // at 10
  EXPECT_NEAR(at(rt, 10.5), 0.5, kTol);
  Command stop;
  stop.kind = CommandKind::kStop;
  stop.action = test::actionIndex(*lib_, "Hold");
  rt.schedule(stop, 3.0);  // in the past: now (10.5), at level 0.5
  EXPECT_NEAR(at(rt, 11.5), 0.25, kTol);
  rt.setAlpha(g, 1.0, 0.0);
  EXPECT_EQ(at(rt, 11.5), 0.0f);
}

TEST_F(RuntimeTest, SpeedZeroPausesTheClock) {
  Runtime rt = play("group g alpha 0\nat 0 start Hold in g\nat 0.5 speed Hold 0\nat 10 speed Hold 1\n");
  EXPECT_NEAR(at(rt, 0.5), 0.5, kTol);
  EXPECT_NEAR(at(rt, 9.0), 0.5, kTol);     // frozen at clock 0.5
  EXPECT_NEAR(at(rt, 10.25), 0.75, kTol);  // running again: clock 0.75
}

TEST(RuntimeStop, ZeroFadeOutEndsAtOnce) {
  auto lib = test::makeLibrary({"a"}, "", "Action Cut 0 inf 0\na 0 0 inf 0 constant 1\n");
  Runtime rt(lib);
  auto g = rt.declareGroup("g", 0.0);
  rt.start(0, g);
  rt.advanceTo(1.0);
  EXPECT_NEAR(weightOf(rt, "a"), 1.0, kTol);
  rt.stop(0);
  rt.advanceTo(1.0);
  EXPECT_EQ(weightOf(rt, "a"), 0.0f);
  EXPECT_EQ(rt.activeInstances(), 0u);
}

TEST(RuntimeSeeds, EachRandomEntryHasItsOwnSeed) {
  // Two identical noise entries in one action, and the same action under two seeds.
  auto lib = test::makeLibrary({"a", "b"}, "", "Action N 0 inf 0\na 0 0 inf 0 noise 1 1\nb 0 0 inf 0 noise 1 1\n");
  RuntimeOptions o1, o2;
  o1.seed = 1;
  o2.seed = 2;
  Runtime r1(lib, o1), r1b(lib, o1), r2(lib, o2);
  for (Runtime* r : {&r1, &r1b, &r2}) r->start(0, r->declareGroup("g", 0.0));
  int a_ne_b = 0, seed_differs = 0;
  for (int k = 1; k <= 40; ++k) {
    double t = k * 0.37;
    r1.advanceTo(t);
    r1b.advanceTo(t);
    r2.advanceTo(t);
    EXPECT_EQ(r1.weights()[0], r1b.weights()[0]);
    EXPECT_EQ(r1.weights()[1], r1b.weights()[1]);
    a_ne_b += r1.weights()[0] != r1.weights()[1];
    seed_differs += r1.weights()[0] != r2.weights()[0];
  }
  EXPECT_GT(a_ne_b, 35);
  EXPECT_GT(seed_differs, 35);
}

TEST(ActionLibraryBle, ATableOfAnotherRigIsRejected) {
  ExpressionTable t1({"a", "b"}), t2({"a", "c"});
  ActionLibrary lib(t1);
  DiagnosticSink sink;
  EXPECT_FALSE(lib.add({}, t2, sink));
  EXPECT_THAT(test::errors(sink), ::testing::ElementsAre("error: the expression table's BLE differs from the action "
                                                         "library's"));
}

TEST_F(RuntimeTest, LevelsAreInspectable) {
  Runtime rt = play("group g alpha 0\nat 0 start Hold in g\n");
  rt.advanceTo(0.25);
  EXPECT_NEAR(rt.actionLevel(test::actionIndex(*lib_, "Hold")), 0.25, 1e-12);
  EXPECT_TRUE(rt.isPlaying(test::actionIndex(*lib_, "Hold")));
  EXPECT_FALSE(rt.isPlaying(test::actionIndex(*lib_, "Short")));
}

}  // namespace
}  // namespace iface::anim
