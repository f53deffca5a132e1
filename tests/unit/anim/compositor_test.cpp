// Composition (paper 4.3): W_scene = W_scene * alpha + W_group * (1 - alpha) for each group in
// order, with the per-expression coverage of compositor.h. Every expectation is the formula
// worked out by hand.
#include "iface/anim/compositor.h"

#include <gtest/gtest.h>

#include <vector>

#include "unit/anim/helpers.h"

namespace iface::anim {
namespace {

using test::kTol;

TEST(ComposeLayer, FullCoverageIsThePaperFormula) {
  std::vector<float> scene = {1, 2};
  const std::vector<float> w = {3, 5}, c = {1, 1};
  composeLayer(scene, w, c, 0.25);
  EXPECT_NEAR(scene[0], 1 * 0.25 + 3 * 0.75, kTol);  // 2.5
  EXPECT_NEAR(scene[1], 2 * 0.25 + 5 * 0.75, kTol);  // 4.25
}

TEST(ComposeLayer, UncoveredExpressionsAreLeftAlone) {
  std::vector<float> scene = {1, 2};
  const std::vector<float> w = {0, 4}, c = {0, 1};
  composeLayer(scene, w, c, 0.0);  // opaque, but it drives only the second expression
  EXPECT_EQ(scene[0], 1.0f);
  EXPECT_NEAR(scene[1], 4.0, kTol);
}

TEST(ComposeLayer, HalfFadedActionBlendsHalfwayTowardTheLayersBeneath) {
  // Beneath: 1. The action's value 3 at level 0.5: W_group = 1.5, coverage 0.5; alpha 0.25.
  // alpha_e = 1 - 0.75 * 0.5 = 0.625; scene = 1 * 0.625 + 1.5 * 0.75 = 1.75.
  // The same as beneath + L (1 - alpha)(v - beneath) = 1 + 0.5 * 0.75 * 2.
  std::vector<float> scene = {1};
  const std::vector<float> w = {1.5f}, c = {0.5f};
  composeLayer(scene, w, c, 0.25);
  EXPECT_NEAR(scene[0], 1.75, kTol);
}

TEST(ComposeLayer, CoverageAboveOneIsClamped) {
  // Two actions of a group cross-fading at 0.7 and 0.6 (sum 1.3): opaque, weights summed.
  std::vector<float> scene = {10};
  const std::vector<float> w = {0.7f * 2 + 0.6f * 1}, c = {1.3f};
  composeLayer(scene, w, c, 0.0);
  EXPECT_NEAR(scene[0], 2.0, kTol);  // 10 * (1 - 1 * 1) + 2 * 1
}

TEST(ComposeLayer, AlphaOneIsTransparentAlphaZeroOpaque) {
  std::vector<float> scene = {1};
  const std::vector<float> w = {7}, c = {1};
  composeLayer(scene, w, c, 1.0);
  EXPECT_EQ(scene[0], 1.0f);
  composeLayer(scene, w, c, 0.0);
  EXPECT_EQ(scene[0], 7.0f);
}

// Three groups on one expression, each fully covering it:
//   A: value 1, alpha 0.5;  B: value 3, alpha 0.25;  C: value -2, alpha 0 (opaque).
class ThreeGroups : public ::testing::Test {
 protected:
  void SetUp() override {
    a_ = comp_.addGroup("A", 0.5);
    b_ = comp_.addGroup("B", 0.25);
    c_ = comp_.addGroup("C", 0.0);
  }
  float run(std::vector<std::uint32_t> order, std::vector<std::uint32_t> groups) {
    comp_.reorder(order);
    comp_.clearLayers();
    const float values[3] = {1, 3, -2};
    for (std::uint32_t g : groups) {
      comp_.layerWeights(g)[0] = values[g];
      comp_.layerCoverage(g)[0] = 1;
    }
    std::vector<float> scene(1);
    comp_.compose(0.0, scene);
    return scene[0];
  }
  Compositor comp_{1};
  std::uint32_t a_ = 0, b_ = 0, c_ = 0;
};

TEST_F(ThreeGroups, TwoGroupsInBothOrders) {
  // A then B: 0 * 0.5 + 1 * 0.5 = 0.5;  0.5 * 0.25 + 3 * 0.75 = 2.375
  EXPECT_NEAR(run({a_, b_, c_}, {a_, b_}), 2.375, kTol);
  // B then A: 0 * 0.25 + 3 * 0.75 = 2.25;  2.25 * 0.5 + 1 * 0.5 = 1.625
  EXPECT_NEAR(run({b_, a_, c_}, {a_, b_}), 1.625, kTol);
}

TEST_F(ThreeGroups, ThreeGroupsInThreeOrders) {
  // A, B, C: C is opaque and last: -2.
  EXPECT_NEAR(run({a_, b_, c_}, {a_, b_, c_}), -2.0, kTol);
  // C, A, B: -2;  -2 * 0.5 + 1 * 0.5 = -0.5;  -0.5 * 0.25 + 3 * 0.75 = 2.125
  EXPECT_NEAR(run({c_, a_, b_}, {a_, b_, c_}), 2.125, kTol);
  // A, C, B: 0.5;  -2;  -2 * 0.25 + 2.25 = 1.75
  EXPECT_NEAR(run({a_, c_, b_}, {a_, b_, c_}), 1.75, kTol);
}

TEST_F(ThreeGroups, GroupsWithoutActionsAreSkipped) {
  EXPECT_NEAR(run({a_, b_, c_}, {a_}), 0.5, kTol);  // 0 * 0.5 + 1 * 0.5; B and C untouched
}

TEST(Compositor, ReorderMovesTheListedGroupsAmongTheirPlaces) {
  Compositor comp(1);
  for (const char* n : {"g0", "g1", "g2", "g3", "g4"}) comp.addGroup(n, 0);
  const std::vector<std::uint32_t> swap = {4, 1};
  comp.reorder(swap);  // g1 and g4 hold places 1 and 4; they get them in the order g4, g1
  EXPECT_EQ(std::vector<std::uint32_t>(comp.order().begin(), comp.order().end()),
            (std::vector<std::uint32_t>{0, 4, 2, 3, 1}));
  const std::vector<std::uint32_t> all = {3, 2, 1, 0, 4};
  comp.reorder(all);
  EXPECT_EQ(std::vector<std::uint32_t>(comp.order().begin(), comp.order().end()), all);
}

TEST(Compositor, AlphaRampsLinearly) {
  Compositor comp(1);
  auto g = comp.addGroup("g", 0.2);
  comp.setAlpha(g, 1.0, 2.0, 4.0);  // from t = 2: 0.2 -> 1 over 4 s
  EXPECT_NEAR(comp.alpha(g, 1.0), 0.2, 1e-12);
  EXPECT_NEAR(comp.alpha(g, 2.0), 0.2, 1e-12);
  EXPECT_NEAR(comp.alpha(g, 4.0), 0.6, 1e-12);  // 0.2 + 0.8 * 2 / 4
  EXPECT_NEAR(comp.alpha(g, 6.0), 1.0, 1e-12);
  EXPECT_NEAR(comp.alpha(g, 9.0), 1.0, 1e-12);
  comp.setAlpha(g, 0.0, 5.0, 0.0);  // mid-ramp (0.2 + 0.8 * 3/4 = 0.8), then a jump to 0
  EXPECT_EQ(comp.alpha(g, 5.0), 0.0);
  comp.setAlpha(g, 1.0, 6.0, 2.0);
  comp.setAlpha(g, 0.0, 7.0, 1.0);  // ramps from where the previous ramp was: 0.5 at t = 7
  EXPECT_NEAR(comp.alpha(g, 7.5), 0.25, 1e-12);
}

}  // namespace
}  // namespace iface::anim
