// Actions: entry weights add up, the action envelope scales them, named expressions spread over
// the BLE; values by hand from paper 4.1.
#include <gtest/gtest.h>

#include "unit/anim/helpers.h"

namespace iface::anim {
namespace {

using test::kTol;
using test::makeLibrary;

const std::vector<std::string> kBle = {"a", "b", "c"};

TEST(Action, EntryWeightsAddUp) {
  auto lib = makeLibrary(kBle, "", R"(
Action Two 0 inf 0
a 0 0 inf 0 constant 0.3
a 0 0 inf 0 constant 0.2   # the same expression twice: 0.3 + 0.2
b 1 0 inf 0 constant 1     # starts at 1 s
)");
  const Action& act = (*lib)[0];
  auto w = act.evaluate(0.5, 3);
  EXPECT_NEAR(w[0], 0.5, kTol);
  EXPECT_EQ(w[1], 0.0f);
  w = act.evaluate(2.0, 3);
  EXPECT_NEAR(w[0], 0.5, kTol);
  EXPECT_NEAR(w[1], 1.0, kTol);
  EXPECT_EQ(w[2], 0.0f);
}

TEST(Action, TheActionEnvelopeScalesEveryEntry) {
  auto lib = makeLibrary(kBle, "", R"(
Action Env 1 2 1       # fade in 1 s, hold 2 s, fade out 1 s
a 0 0 inf 0 constant 0.8
b 0 2 inf 0 constant 1  # its own fade in over 2 s
)");
  const Action& act = (*lib)[0];
  EXPECT_EQ(act.length(), 4.0);
  auto w = act.evaluate(0.5, 3);
  EXPECT_NEAR(w[0], 0.8 * 0.5, kTol);         // action level 0.5
  EXPECT_NEAR(w[1], 1.0 * 0.25 * 0.5, kTol);  // entry level 0.5 / 2, action level 0.5
  w = act.evaluate(2.0, 3);
  EXPECT_NEAR(w[0], 0.8, kTol);
  EXPECT_NEAR(w[1], 1.0, kTol);
  w = act.evaluate(3.5, 3);  // action fading out: 1 - (3.5 - 3) / 1
  EXPECT_NEAR(w[0], 0.8 * 0.5, kTol);
  w = act.evaluate(4.0, 3);
  EXPECT_EQ(w[0], 0.0f);
}

TEST(Action, NamedExpressionsSpreadOverTheBle) {
  auto lib = makeLibrary(kBle, "both = a + 0.5*b\nneg [0 -1 2]\n", R"(
Action Named 0 inf 0
both 0 0 inf 0 constant 2
neg 0 0 inf 0 constant 0.5
)");
  auto w = (*lib)[0].evaluate(1.0, 3);
  EXPECT_NEAR(w[0], 2.0, kTol);                 // both: 2 * 1
  EXPECT_NEAR(w[1], 2 * 0.5 + 0.5 * -1, kTol);  // both: 2 * 0.5, neg: 0.5 * -1 = 0.5
  EXPECT_NEAR(w[2], 0.5 * 2, kTol);             // neg: 0.5 * 2
  auto driven = (*lib)[0].driven();
  EXPECT_EQ(std::vector<std::uint32_t>(driven.begin(), driven.end()), (std::vector<std::uint32_t>{0, 1, 2}));
}

TEST(Action, CoverageIsTheSumOfDrivingEntryLevels) {
  auto lib = makeLibrary(kBle, "", R"(
Action Cov 0 inf 0
a 0 2 inf 0 constant 5
b 0 0 inf 0 constant 0     # drives b at 0: covers it
)");
  std::vector<float> w(3, 0.0f), c(3, 0.0f);
  (*lib)[0].accumulate(1.0, 0.5, 0, w, c);  // entry a at 1/2, action level 0.5
  EXPECT_NEAR(w[0], 5 * 0.5 * 0.5, kTol);
  EXPECT_NEAR(c[0], 0.25, kTol);
  EXPECT_EQ(w[1], 0.0f);
  EXPECT_NEAR(c[1], 0.5, kTol);
  EXPECT_EQ(c[2], 0.0f);  // c is not driven
}

}  // namespace
}  // namespace iface::anim
