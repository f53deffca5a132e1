// Every curve kind against values worked out by hand from its definition (curve.h, noise.h,
// docs/animation.md).
#include "iface/anim/curve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "iface/anim/noise.h"

namespace iface::anim {
namespace {

constexpr double kEps = 1e-12;

TEST(Curve, ConstantIsItsValueAtAnyTime) {
  Curve c = Curve::constant(0.7);
  EXPECT_EQ(c.evaluate(-3.0), 0.7);
  EXPECT_EQ(c.evaluate(0.0), 0.7);
  EXPECT_EQ(c.evaluate(1e6), 0.7);
}

TEST(Curve, LinearInterpolatesBetweenKeysAndHoldsOutside) {
  const std::vector<double> keys = {0, 0, 2, 4, 3, 1};  // (0,0) (2,4) (3,1)
  Curve c = Curve::linear(keys);
  EXPECT_NEAR(c.evaluate(1.0), 2.0, kEps);  // 0 + (4 - 0) * (1 - 0) / 2
  EXPECT_NEAR(c.evaluate(2.5), 2.5, kEps);  // 4 + (1 - 4) * 0.5
  EXPECT_NEAR(c.evaluate(0.5), 1.0, kEps);  // 4 * 0.25
  EXPECT_EQ(c.evaluate(2.0), 4.0);          // exactly on a key
  EXPECT_EQ(c.evaluate(3.0), 1.0);
  EXPECT_EQ(c.evaluate(-1.0), 0.0);  // before the first key: its value
  EXPECT_EQ(c.evaluate(10.0), 1.0);  // after the last key: its value
}

TEST(Curve, LinearWithOneKeyIsConstant) {
  const std::vector<double> keys = {2, 5};
  Curve c = Curve::linear(keys);
  EXPECT_EQ(c.evaluate(0.0), 5.0);
  EXPECT_EQ(c.evaluate(3.0), 5.0);
}

// The Sneeze's rotx keys (paper 4.1): (0,0) (3.5,1) (4,-2) (5,-2) (7,0).
const std::vector<double> kSneezeKeys = {0, 0, 3.5, 1, 4, -2, 5, -2, 7, 0};

TEST(Curve, SplineTangentsAreCatmullRomWithFlatEnds) {
  Curve c = Curve::spline(kSneezeKeys);
  ASSERT_EQ(c.keys().size(), 5u);
  EXPECT_EQ(c.keys()[0].m, 0.0);                // end key: flat
  EXPECT_NEAR(c.keys()[1].m, -0.5, kEps);       // (-2 - 0) / (4 - 0)
  EXPECT_NEAR(c.keys()[2].m, -2.0, kEps);       // (-2 - 1) / (5 - 3.5)
  EXPECT_NEAR(c.keys()[3].m, 2.0 / 3.0, kEps);  // (0 - -2) / (7 - 4)
  EXPECT_EQ(c.keys()[4].m, 0.0);                // end key: flat
}

TEST(Curve, SplinePassesThroughItsKeysExactly) {
  Curve c = Curve::spline(kSneezeKeys);
  EXPECT_EQ(c.evaluate(0.0), 0.0);
  EXPECT_EQ(c.evaluate(3.5), 1.0);
  EXPECT_EQ(c.evaluate(4.0), -2.0);
  EXPECT_EQ(c.evaluate(5.0), -2.0);
  EXPECT_EQ(c.evaluate(7.0), 0.0);
}

TEST(Curve, SplineMidpointsFollowTheHermiteFormula) {
  // At the middle of a segment of length D the Hermite basis gives
  //   p = (v0 + v1) / 2 + D (m0 - m1) / 8.
  Curve c = Curve::spline(kSneezeKeys);
  EXPECT_NEAR(c.evaluate(1.75), 0.5 + 3.5 * (0.0 - -0.5) / 8, kEps);        // 0.71875
  EXPECT_NEAR(c.evaluate(3.75), -0.5 + 0.5 * (-0.5 - -2.0) / 8, kEps);      // -0.40625
  EXPECT_NEAR(c.evaluate(4.5), -2.0 + 1.0 * (-2.0 - 2.0 / 3.0) / 8, kEps);  // -2.3333...
  EXPECT_NEAR(c.evaluate(6.0), -1.0 + 2.0 * (2.0 / 3.0 - 0.0) / 8, kEps);   // -0.8333...
}

TEST(Curve, SplineIsC1AtTheKeysAndAtTheHolds) {
  Curve c = Curve::spline(kSneezeKeys);
  const double h = 1e-6;
  const double expected_slope[5] = {0.0, -0.5, -2.0, 2.0 / 3.0, 0.0};
  const double times[5] = {0, 3.5, 4, 5, 7};
  for (int i = 0; i < 5; ++i) {
    double t = times[i];
    double left = (c.evaluate(t) - c.evaluate(t - h)) / h;
    double right = (c.evaluate(t + h) - c.evaluate(t)) / h;
    EXPECT_NEAR(left, expected_slope[i], 1e-4) << "t = " << t;
    EXPECT_NEAR(right, expected_slope[i], 1e-4) << "t = " << t;
  }
  EXPECT_EQ(c.evaluate(-2.0), 0.0);
  EXPECT_EQ(c.evaluate(9.0), 0.0);
}

TEST(Curve, SineWithAmplitudeFrequencyPhaseOffset) {
  Curve c = Curve::sine(2.0, 0.5, 0.0, 1.0);  // 1 + 2 sin(2 pi 0.5 t)
  EXPECT_NEAR(c.evaluate(0.0), 1.0, kEps);
  EXPECT_NEAR(c.evaluate(0.5), 3.0, kEps);           // sin(pi/2) = 1
  EXPECT_NEAR(c.evaluate(1.0), 1.0, kEps);           // sin(pi) = 0
  EXPECT_NEAR(c.evaluate(1.5), -1.0, kEps);          // sin(3 pi/2) = -1
  Curve quarter = Curve::sine(2.0, 0.5, 0.25, 1.0);  // a quarter period ahead
  EXPECT_NEAR(quarter.evaluate(0.0), 3.0, kEps);
  auto made = Curve::make(CurveKind::kSine, std::vector<double>{1.0, 2.0});  // phase 0, offset 0
  ASSERT_TRUE(made);
  EXPECT_NEAR(made->evaluate(0.125), 1.0, kEps);  // sin(2 pi * 2 * 0.125) = sin(pi/2)
}

TEST(Curve, CosineWithAmplitudeFrequencyPhaseOffset) {
  Curve c = Curve::cosine(1.0, 1.0);  // cos(2 pi t)
  EXPECT_NEAR(c.evaluate(0.0), 1.0, kEps);
  EXPECT_NEAR(c.evaluate(0.25), 0.0, kEps);
  EXPECT_NEAR(c.evaluate(0.5), -1.0, kEps);
  Curve shifted = Curve::cosine(0.5, 1.0, 0.5, 0.25);  // 0.25 + 0.5 cos(2 pi (t + 0.5))
  EXPECT_NEAR(shifted.evaluate(0.0), -0.25, kEps);     // 0.25 + 0.5 * cos(pi)
}

TEST(Curve, ImpulseWithoutJitterPulsesInTheMiddleOfEachInterval) {
  // Interval 4 s, no jitter, width 0.4 s: centres at 2, 6, 10, ...
  Curve c = Curve::impulse(4.0, 0.0, 0.4);
  EXPECT_NEAR(c.evaluate(2.0), 1.0, kEps);  // centre
  EXPECT_NEAR(c.evaluate(1.9), 0.5, kEps);  // a quarter width before: (1 + cos(-pi/2)) / 2
  EXPECT_NEAR(c.evaluate(2.1), 0.5, kEps);
  EXPECT_EQ(c.evaluate(1.8), 0.0);  // edge of the pulse
  EXPECT_EQ(c.evaluate(0.0), 0.0);
  EXPECT_EQ(c.evaluate(4.0), 0.0);
  EXPECT_NEAR(c.evaluate(6.0), 1.0, kEps);
  EXPECT_NEAR(c.evaluate(10.0), 1.0, kEps);
  EXPECT_NEAR(Curve::impulseCenter(3, 4.0, 0.0, 99), 14.0, kEps);  // (3 + 1/2) * 4
}

TEST(Curve, ImpulseWithJitterStaysInItsSlotAndKeepsTheMeanInterval) {
  const double interval = 4.0, jitter = 1.5, width = 0.4;
  Curve c = Curve::impulse(interval, jitter, width);
  const std::uint64_t seed = 7;
  int moved = 0;
  std::vector<double> centres;
  for (std::int64_t k = 0; k < 1000; ++k) {
    double centre = Curve::impulseCenter(k, interval, jitter, seed);
    double nominal = (static_cast<double>(k) + 0.5) * interval;
    EXPECT_LE(std::fabs(centre - nominal), jitter);
    if (std::fabs(centre - nominal) > 0.1) ++moved;
    EXPECT_NEAR(c.evaluate(centre, seed), 1.0, 1e-9);
    EXPECT_EQ(c.evaluate(centre - width / 2 - 1e-9, seed), 0.0);
    EXPECT_EQ(c.evaluate(centre + width / 2 + 1e-9, seed), 0.0);
    centres.push_back(centre);
  }
  EXPECT_GT(moved, 800);  // the pulses are not where a metronome would put them
  // (c[999] - c[0]) / 999 = 4 + J (e999 - e0) / 999 with |e| <= 1: within 2 J / 999 of 4.
  EXPECT_NEAR((centres.back() - centres.front()) / 999.0, interval, 2 * jitter / 999.0);
  // Between pulses the curve is 0: sample a slot finely and find exactly one bump.
  int rising = 0;
  double prev = 0;
  for (double t = 40.0; t < 44.0; t += 0.001) {
    double v = c.evaluate(t, seed);
    if (v > 0 && prev == 0) ++rising;
    prev = v;
  }
  EXPECT_EQ(rising, 1);
}

TEST(Curve, ImpulseIsDeterministicForASeed) {
  Curve c = Curve::impulse(3.0, 1.0, 0.3);
  for (std::int64_t k = 0; k < 50; ++k)
    EXPECT_EQ(Curve::impulseCenter(k, 3.0, 1.0, 42), Curve::impulseCenter(k, 3.0, 1.0, 42));
  int different = 0;
  for (std::int64_t k = 0; k < 50; ++k)
    if (Curve::impulseCenter(k, 3.0, 1.0, 42) != Curve::impulseCenter(k, 3.0, 1.0, 43)) ++different;
  EXPECT_GT(different, 45);
  for (double t = 0; t < 30; t += 0.01) EXPECT_EQ(c.evaluate(t, 5), c.evaluate(t, 5));
}

TEST(Noise, FadeCurveValues) {
  EXPECT_EQ(noiseFade(0.0), 0.0);
  EXPECT_EQ(noiseFade(1.0), 1.0);
  EXPECT_EQ(noiseFade(0.5), 0.5);           // 6/32 - 15/16 + 10/8 = 0.1875 - 0.9375 + 1.25
  EXPECT_EQ(noiseFade(0.25), 0.103515625);  // 6/1024 - 15/256 + 10/64
}

TEST(Noise, IsZeroAtLatticePointsAndFollowsTheGradientFormula) {
  const std::uint64_t seed = 1234;
  for (int i = -5; i <= 5; ++i) EXPECT_EQ(perlinNoise1(i, seed), 0.0);
  for (std::int64_t i = 0; i < 20; ++i) {
    double g0 = noiseGradient(i, seed), g1 = noiseGradient(i + 1, seed);
    ASSERT_GE(g0, -1.0);
    ASSERT_LT(g0, 1.0);
    double x = static_cast<double>(i);
    // f = 1/2, s = 1/2: 2 (g0/4 - g1/4) = (g0 - g1) / 2
    EXPECT_NEAR(perlinNoise1(x + 0.5, seed), 0.5 * (g0 - g1), kEps);
    // f = 1/4, s = 0.103515625: 2 ((1 - s) g0 / 4 + s g1 (-3/4))
    const double s = 0.103515625;
    EXPECT_NEAR(perlinNoise1(x + 0.25, seed), 2 * ((1 - s) * g0 * 0.25 - s * g1 * 0.75), kEps);
  }
}

TEST(Noise, IsBoundedSmoothAndDeterministic) {
  double prev = perlinNoise1(0.0, 9);
  int sign_changes = 0;
  for (int k = 1; k <= 100000; ++k) {
    double x = k * 0.001;
    double v = perlinNoise1(x, 9);
    ASSERT_LE(std::fabs(v), 1.0);
    // |dn/dx| <= 2 * (1 + max |fade'| * ...) is small: neighbouring samples stay close.
    ASSERT_LT(std::fabs(v - prev), 0.01);
    if ((v > 0) != (prev > 0)) ++sign_changes;
    prev = v;
    ASSERT_EQ(v, perlinNoise1(x, 9));
  }
  EXPECT_GT(sign_changes, 50);  // it wanders
  int different = 0;
  for (int k = 0; k < 100; ++k)
    if (perlinNoise1(k + 0.37, 9) != perlinNoise1(k + 0.37, 10)) ++different;
  EXPECT_EQ(different, 100);
}

TEST(Curve, NoiseScalesFrequencyAndAmplitude) {
  Curve c = Curve::noise(0.3, 0.6);  // the Sneeze's rotz: 0.6 * noise(0.3 t + o)
  const double o = noiseOffset(3);
  EXPECT_GE(o, 0.0);
  EXPECT_LT(o, 1.0);
  for (double t = 0; t < 20; t += 0.37) EXPECT_NEAR(c.evaluate(t, 3), 0.6 * perlinNoise1(0.3 * t + o, 3), kEps);
  // 2 t + o is a lattice point at t = (1 - o) / 2: there the noise is 0.
  EXPECT_NEAR(Curve::noise(2.0, 5.0).evaluate((1.0 - o) / 2.0, 3), 0.0, 1e-12);
  EXPECT_NE(noiseOffset(3), noiseOffset(4));
}

TEST(CurveParams, CountsAndValuesAreChecked) {
  auto check = [](CurveKind k, std::vector<double> p) {
    auto e = checkCurveParams(k, p);
    return e ? e->message : std::string();
  };
  EXPECT_EQ(check(CurveKind::kConstant, {1}), "");
  EXPECT_EQ(check(CurveKind::kConstant, {1, 2}), "curve 'constant' takes 1 parameter (value), found 2 parameters");
  EXPECT_EQ(check(CurveKind::kConstant, {}), "curve 'constant' takes 1 parameter (value), found 0 parameters");
  EXPECT_EQ(check(CurveKind::kSpline, {0, 0, 1}), "curve 'spline' takes (time value) pairs, found 3 numbers");
  EXPECT_EQ(check(CurveKind::kLinear, {0, 0, 2, 1, 2, 3}),
            "key time 2 of curve 'linear' is not after the previous key time 2");
  EXPECT_EQ(checkCurveParams(CurveKind::kLinear, std::vector<double>{0, 0, 2, 1, 2, 3})->param, 4u);
  EXPECT_EQ(check(CurveKind::kSine, {1}),
            "curve 'sine' takes 2 to 4 parameters (amplitude frequency [phase [offset]]), found 1 parameter");
  EXPECT_EQ(check(CurveKind::kCosine, {1, 2, 3, 4}), "");
  EXPECT_EQ(check(CurveKind::kImpulse, {4, 1, 0.2}), "");
  EXPECT_EQ(check(CurveKind::kImpulse, {0, 0, 0.2}), "impulse interval must be greater than 0, found 0");
  EXPECT_EQ(check(CurveKind::kImpulse, {4, 0, 5}), "impulse width 5 is longer than the interval 4");
  EXPECT_EQ(check(CurveKind::kImpulse, {4, 2, 0.2}),
            "impulse jitter 2 is larger than (interval - width) / 2 = 1.9: pulses could overlap");
  EXPECT_EQ(check(CurveKind::kNoise, {-1, 1}), "noise frequency must not be negative, found -1");
  EXPECT_EQ(check(CurveKind::kNoise, {1}), "curve 'noise' takes 2 parameters (frequency amplitude), found 1 parameter");
  EXPECT_FALSE(Curve::make(CurveKind::kNoise, std::vector<double>{1}).has_value());
}

TEST(CurveNames, RoundTrip) {
  for (std::size_t i = 0; i < kCurveKindCount; ++i) {
    auto k = static_cast<CurveKind>(i);
    EXPECT_EQ(curveFromName(curveName(k)), k);
  }
  EXPECT_FALSE(curveFromName("Spline").has_value());  // case-sensitive
}

}  // namespace
}  // namespace iface::anim
