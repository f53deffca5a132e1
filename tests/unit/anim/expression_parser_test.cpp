// Expression sets: arrays over the BLE and sums (paper 3), with every diagnostic's position.
#include "parsers/anim/expression_parser.h"

#include <gtest/gtest.h>

#include "unit/anim/helpers.h"

namespace iface::anim {
namespace {

using test::errors;
using ::testing::ElementsAre;

const std::vector<std::string> kBle = {"blink_left", "blink_right", "smile_left", "smile_right"};

struct Loaded {
  DiagnosticSink sink;
  ExpressionTable table{kBle};
};
std::unique_ptr<Loaded> load(const std::string& text) {
  auto l = std::make_unique<Loaded>();
  loadExpressions(text, "test.set", l->table, l->sink);
  return l;
}
std::vector<double> weightsOf(const Loaded& l, const std::string& name) {
  auto w = l.table.weights(name);
  EXPECT_TRUE(w.has_value()) << name;
  return w.value_or(std::vector<double>{});
}

TEST(ExpressionSet, ArraysAndSums) {
  auto l = load(
      "# arrays over the BLE, in rig order\n"
      "smirk [0 0 0.8 0.1]\n"
      "blink = blink_left + blink_right\n"
      "smile = 0.5*smile_left + smile_right*0.5   # either side of the '*'\n"
      "wink = blink_left - 0.5*smirk\n"
      "odd = -blink + 2*smile -0.25*smirk\n"
      "multi = blink_left\n"
      "   + smile_right          # a sum may go on over lines\n"
      "comma [1, 2, 3, 4]\n");
  EXPECT_EQ(l->sink.formatAll(), "");
  EXPECT_EQ(weightsOf(*l, "smirk"), (std::vector<double>{0, 0, 0.8, 0.1}));
  EXPECT_EQ(weightsOf(*l, "blink"), (std::vector<double>{1, 1, 0, 0}));
  EXPECT_EQ(weightsOf(*l, "smile"), (std::vector<double>{0, 0, 0.5, 0.5}));
  EXPECT_EQ(weightsOf(*l, "wink"), (std::vector<double>{1, 0, -0.4, -0.05}));  // 1; 0; -0.5*0.8; -0.5*0.1
  // -blink + 2 smile - 0.25 smirk = (-1, -1, 1 - 0.2, 1 - 0.025)
  auto odd = weightsOf(*l, "odd");
  ASSERT_EQ(odd.size(), 4u);
  EXPECT_EQ(odd[0], -1.0);
  EXPECT_EQ(odd[1], -1.0);
  EXPECT_NEAR(odd[2], 0.8, 1e-15);
  EXPECT_NEAR(odd[3], 0.975, 1e-15);
  EXPECT_EQ(weightsOf(*l, "multi"), (std::vector<double>{1, 0, 0, 1}));
  EXPECT_EQ(weightsOf(*l, "comma"), (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(weightsOf(*l, "smile_left"), (std::vector<double>{0, 0, 1, 0}));  // a BLE name: a unit vector
}

TEST(ExpressionSet, SumsMayReferForwardAndAcrossSets) {
  auto l = load("both = blink + smile_left\nblink = blink_left + blink_right\n");
  EXPECT_EQ(l->sink.formatAll(), "");
  EXPECT_EQ(weightsOf(*l, "both"), (std::vector<double>{1, 1, 1, 0}));
  loadExpressions("twice = 2*both\n", "second.set", l->table, l->sink);
  EXPECT_EQ(l->sink.formatAll(), "");
  EXPECT_EQ(weightsOf(*l, "twice"), (std::vector<double>{2, 2, 2, 0}));
}

TEST(ExpressionSet, WrongWeightCount) {
  EXPECT_THAT(errors(load("x [1 2 3]\n")->sink),
              ElementsAre("1:3: error: expression 'x' has 3 weights; the rig has 4 BLE expressions"));
}

TEST(ExpressionSet, UnknownNamesCyclesAndDuplicates) {
  auto l = load(
      "a = blink_lef + smile_left\n"  // 1: typo
      "b = c\n"                       // 2: cycle b -> c -> b
      "c = 0.5*b\n"                   // 3
      "d [0 0 0 0]\n"                 // 4
      "d [1 1 1 1]\n"                 // 5: duplicate
      "smile_left = smile_right\n"    // 6: redefines a BLE name
      "e = e + smile_left\n");        // 7: itself
  EXPECT_THAT(
      test::lines(l->sink),
      ElementsAre("5:1: error: expression 'd' is already defined", "4:1: note: the previous definition of 'd' is here",
                  "6:1: error: 'smile_left' is a BLE expression of the rig; a named expression cannot "
                  "redefine it",
                  "1:5: error: unknown expression 'blink_lef' in the definition of 'a' (did you mean "
                  "'blink_left'?)",
                  "3:9: error: expression 'c' refers to itself through 'b'",
                  "7:5: error: expression 'e' refers to itself through 'e'"));
  EXPECT_FALSE(l->table.contains("a"));
  EXPECT_FALSE(l->table.contains("b"));
  EXPECT_TRUE(l->table.contains("d"));
  EXPECT_EQ(weightsOf(*l, "d"), (std::vector<double>{0, 0, 0, 0}));  // the first definition
}

TEST(ExpressionSet, SyntaxErrors) {
  EXPECT_THAT(errors(load("x 1 2\ny [0 0 0 0]\n")->sink),
              ElementsAre("1:3: error: expected '[' or '=' after expression name 'x', found '1'"));
  EXPECT_THAT(errors(load("x [0 0 0\ny [0 0 0 0]\n")->sink),
              ElementsAre("2:1: error: expected a number or ']' in the weights of 'x', found 'y'"));
  EXPECT_THAT(errors(load("x = 2 blink_left\n")->sink),
              ElementsAre("1:7: error: expected '*' after the coefficient in the definition of 'x', found "
                          "'blink_left'"));
  EXPECT_THAT(errors(load("x = blink_left +\n")->sink),
              ElementsAre("2:1: error: expected a term (NAME or NUMBER*NAME) in the definition of 'x', found end of "
                          "file"));
  EXPECT_THAT(errors(load("[1 2]\n")->sink), ElementsAre("1:1: error: expected an expression name, found '['"));
}

}  // namespace
}  // namespace iface::anim
