// Keyframe reduction and the VRML interpolator reference, by hand and against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "iface/bake/reduce.h"
#include "iface/scene/interpolate.h"

namespace iface {
namespace {

// Brute force: every frame within tol of the line between the kept keys around it.
double worstError(const std::vector<float>& v, std::size_t comps, const std::vector<std::size_t>& keep) {
  double worst = 0;
  for (std::size_t k = 0; k + 1 < keep.size(); ++k)
    for (std::size_t f = keep[k]; f <= keep[k + 1]; ++f) {
      double u = static_cast<double>(f - keep[k]) / static_cast<double>(keep[k + 1] - keep[k]);
      for (std::size_t c = 0; c < comps; ++c) {
        double a = v[keep[k] * comps + c], b = v[keep[k + 1] * comps + c];
        worst = std::max(worst, std::fabs(a + (b - a) * u - v[f * comps + c]));
      }
    }
  return worst;
}

TEST(Reduce, StraightLinesNeedTwoKeysCornersThree) {
  std::vector<float> ramp;
  for (int f = 0; f < 100; ++f) ramp.push_back(0.01f * f);
  EXPECT_EQ(reduceLinear(ramp, 100, 1, 1e-6), (std::vector<std::size_t>{0, 99}));
  std::vector<float> tent;  // up for 50 frames, down for 50
  for (int f = 0; f < 101; ++f) tent.push_back(f <= 50 ? f : 100 - f);
  EXPECT_EQ(reduceLinear(tent, 101, 1, 1e-6), (std::vector<std::size_t>{0, 50, 100}));
  // Two components: the second has its corner elsewhere; both corners are kept.
  std::vector<float> two;
  for (int f = 0; f < 101; ++f) {
    two.push_back(f <= 50 ? f : 100 - f);
    two.push_back(f <= 30 ? 0 : f - 30);
  }
  EXPECT_EQ(reduceLinear(two, 101, 2, 1e-6), (std::vector<std::size_t>{0, 30, 50, 100}));
  std::vector<float> one = {5};
  EXPECT_EQ(reduceLinear(one, 1, 1, 0.1), (std::vector<std::size_t>{0}));
}

TEST(Reduce, RandomCurvesStayWithinTolerance) {
  std::mt19937 rng(11);
  std::normal_distribution<float> step(0, 0.01f);
  for (int round = 0; round < 20; ++round) {
    std::size_t frames = 300, comps = 1 + round % 5;
    std::vector<float> v(frames * comps);
    for (std::size_t c = 0; c < comps; ++c) {
      float x = 0;
      for (std::size_t f = 0; f < frames; ++f) v[f * comps + c] = x += step(rng);
    }
    for (double tol : {0.0, 0.001, 0.01, 0.1}) {
      auto keep = reduceLinear(v, frames, comps, tol);
      EXPECT_EQ(keep.front(), 0u);
      EXPECT_EQ(keep.back(), frames - 1);
      EXPECT_LE(worstError(v, comps, keep), tol + 1e-6) << tol;
      if (tol == 0.0) {
        EXPECT_GT(keep.size(), frames / 2);
      }
      if (tol == 0.1) {
        EXPECT_LT(keep.size(), frames / 5);
      }
    }
  }
}

// Halving: a tent over 0..8 with its corner at 3 splits [0, 8] at 4, then [0, 4] at 2; [2, 4]
// and [4, 8] are straight except [2, 4], which holds the corner at 3: split at 3.
TEST(Reduce, BisectSplitsAtMiddleFrames) {
  std::vector<float> tent;
  for (int f = 0; f <= 8; ++f) tent.push_back(f <= 3 ? static_cast<float>(f) : static_cast<float>(6 - f) * 0.6f);
  EXPECT_EQ(reduceBisect(tent, 9, 1, 1e-6), (std::vector<std::size_t>{0, 2, 3, 4, 8}));
  std::vector<float> ramp;
  for (int f = 0; f < 100; ++f) ramp.push_back(0.01f * f);
  EXPECT_EQ(reduceBisect(ramp, 100, 1, 1e-6), (std::vector<std::size_t>{0, 99}));
  std::vector<float> one = {5};
  EXPECT_EQ(reduceBisect(one, 1, 1, 0.1), (std::vector<std::size_t>{0}));
}

TEST(Reduce, BisectStaysWithinToleranceOnAFixedGrid) {
  std::mt19937 rng(5);
  std::normal_distribution<float> step(0, 0.01f);
  const std::size_t frames = 301;
  // The frames a halving of [0, 300] can reach: every key must be one of them.
  std::vector<bool> reachable(frames, false);
  std::vector<std::pair<std::size_t, std::size_t>> todo = {{0, frames - 1}};
  reachable[0] = reachable[frames - 1] = true;
  while (!todo.empty()) {
    auto [a, b] = todo.back();
    todo.pop_back();
    if (b - a < 2) continue;
    std::size_t m = (a + b) / 2;
    reachable[m] = true;
    todo.push_back({a, m});
    todo.push_back({m, b});
  }
  for (int round = 0; round < 10; ++round) {
    std::size_t comps = 1 + round % 3;
    std::vector<float> v(frames * comps);
    for (std::size_t c = 0; c < comps; ++c) {
      float x = 0;
      for (std::size_t f = 0; f < frames; ++f) v[f * comps + c] = x += step(rng);
    }
    for (double tol : {0.0, 0.01, 0.1}) {
      auto keep = reduceBisect(v, frames, comps, tol);
      EXPECT_EQ(keep.front(), 0u);
      EXPECT_EQ(keep.back(), frames - 1);
      EXPECT_TRUE(std::is_sorted(keep.begin(), keep.end()));
      EXPECT_LE(worstError(v, comps, keep), tol + 1e-6) << tol;
      for (std::size_t k : keep) EXPECT_TRUE(reachable[k]) << k;
    }
  }
}

// Linear interpolation by place between kept frames, evaluated here: the worst distance (per
// component) from every frame.
double worstPacedError(const std::vector<float>& v, std::size_t comps, const std::vector<std::size_t>& keep,
                       const std::vector<double>& place) {
  double worst = 0;
  for (std::size_t k = 0; k + 1 < keep.size(); ++k) {
    const std::size_t a = keep[k], b = keep[k + 1];
    for (std::size_t f = a; f <= b; ++f) {
      const double u = (place[f] - place[a]) / (place[b] - place[a]);
      for (std::size_t c = 0; c < comps; ++c) {
        const double x = v[a * comps + c] + (v[b * comps + c] - v[a * comps + c]) * u;
        worst = std::max(worst, std::fabs(x - v[f * comps + c]));
      }
    }
  }
  return worst;
}

// An ease along a straight line (x = 10 (f/20)^2, y = x/2 over 21 frames): keyed in time it needs
// a key every few frames; keyed along its path, the two ends, each frame at its place there (the
// middle of the places the tolerance allows: 20 (f/20)^2, by hand from x; y allows twice as many).
TEST(Reduce, PacedKeysAnEaseAlongALineAtItsEnds) {
  std::vector<float> v;
  for (int f = 0; f <= 20; ++f) {
    const float x = 10.0f * (f / 20.0f) * (f / 20.0f);
    v.insert(v.end(), {x, x / 2});
  }
  const double tol = 1e-4;
  EXPECT_GT(reduceLinear(v, 21, 2, tol).size(), 10u);
  const Pace p = reducePaced(v, 21, 2, tol);
  EXPECT_EQ(p.keys, (std::vector<std::size_t>{0, 20}));
  ASSERT_EQ(p.place.size(), 21u);
  EXPECT_EQ(p.place[0], 0);
  EXPECT_EQ(p.place[20], 20);
  for (int f = 1; f < 20; ++f) {
    EXPECT_NEAR(p.place[static_cast<std::size_t>(f)], 20.0 * (f / 20.0) * (f / 20.0), 1e-5) << f;
    EXPECT_GT(p.place[static_cast<std::size_t>(f)], p.place[static_cast<std::size_t>(f - 1)]) << f;
  }
  EXPECT_LE(worstPacedError(v, 2, p.keys, p.place), tol + 1e-6);
}

// A path that turns: along x to (5, 0) by frame 5 at an ease, then along y to (5, 5) by frame 10.
// The turn needs its key; each leg needs none between. A track that moves steadily in time (f / 10)
// is not linear at this pace: it gets keys between the pace's (by halving), and stays within its
// tolerance at every frame.
// A path of 11 frames that eases along x to (5, 0) and then along y to (5, 5), x and y per frame.
std::vector<float> turningPath() {
  std::vector<float> v;
  for (int f = 0; f <= 10; ++f) {
    const float e = f <= 5 ? f / 5.0f : (f - 5) / 5.0f;
    if (f <= 5) v.insert(v.end(), {5 * e * e, 0});
    else v.insert(v.end(), {5, 5 * e * e});
  }
  return v;
}

TEST(Reduce, PacedKeysAtTheTurnsOfAPath) {
  const std::vector<float> v = turningPath();
  const double tol = 1e-3;
  const Pace p = reducePaced(v, 11, 2, tol);
  EXPECT_EQ(p.keys, (std::vector<std::size_t>{0, 5, 10}));
  EXPECT_LE(worstPacedError(v, 2, p.keys, p.place), tol + 1e-6);
  // On the same pace: the first track's x (one component of the path) needs only pace keys.
  std::vector<float> x;
  for (int f = 0; f <= 10; ++f) x.push_back(v[2 * static_cast<std::size_t>(f)]);
  EXPECT_EQ(reduceOnPace(x, 11, 1, tol, p), (std::vector<std::size_t>{0, 5, 10}));
  std::vector<float> steady;
  for (int f = 0; f <= 10; ++f) steady.push_back(f / 10.0f);
  const std::vector<std::size_t> keep = reduceOnPace(steady, 11, 1, tol, p);
  EXPECT_GT(keep.size(), 3u);
  EXPECT_EQ(keep.front(), 0u);
  EXPECT_EQ(keep.back(), 10u);
  EXPECT_TRUE(std::is_sorted(keep.begin(), keep.end()));
  EXPECT_LE(worstPacedError(steady, 1, keep, p.place), tol + 1e-6);
}

// Required keys: the x track of PacedKeysAtTheTurnsOfAPath needs only the pace keys 0, 5, 10;
// asked to keep frame 3 too (a seam point's own key, say), it keeps 0, 3, 5, 10 (no segment
// reaches past 3), and asked to keep pace key 5 it stays 0, 5, 10. A straight track played at
// its time (a pace whose places are the frames, keys 0 and 10) needs keys 0 and 10 only, and
// with frames 2 and 7 required exactly 0, 2, 7, 10.
TEST(Reduce, OnAPaceTheRequiredKeysAreKeptAndNotReachedPast) {
  const std::vector<float> v = turningPath();
  std::vector<float> x;  // the path's x
  for (std::size_t f = 0; f <= 10; ++f) x.push_back(v[2 * f]);
  const double tol = 1e-3;
  const Pace p = reducePaced(v, 11, 2, tol);
  ASSERT_EQ(p.keys, (std::vector<std::size_t>{0, 5, 10}));
  EXPECT_EQ(reduceOnPace(x, 11, 1, tol, p, {3}), (std::vector<std::size_t>{0, 3, 5, 10}));
  EXPECT_EQ(reduceOnPace(x, 11, 1, tol, p, {5}), (std::vector<std::size_t>{0, 5, 10}));
  Pace timed;
  timed.keys = {0, 10};
  for (int f = 0; f <= 10; ++f) timed.place.push_back(f);
  std::vector<float> line;
  for (int f = 0; f <= 10; ++f) line.push_back(0.3f * static_cast<float>(f));
  EXPECT_EQ(reduceOnPace(line, 11, 1, tol, timed), (std::vector<std::size_t>{0, 10}));
  EXPECT_EQ(reduceOnPace(line, 11, 1, tol, timed, {2, 7}), (std::vector<std::size_t>{0, 2, 7, 10}));
}

// Random walks in 1 to 3 components: every frame within the tolerance at its place, places
// increasing, the kept frames at their own places.
TEST(Reduce, PacedKeysStayWithinToleranceOfRandomWalks) {
  std::mt19937 rng(11);
  std::normal_distribution<float> step(0, 0.01f);
  const std::size_t frames = 301;
  for (int round = 0; round < 9; ++round) {
    const std::size_t comps = 1 + round % 3;
    std::vector<float> v(frames * comps);
    for (std::size_t c = 0; c < comps; ++c) {
      float x = 0;
      for (std::size_t f = 0; f < frames; ++f) v[f * comps + c] = x += step(rng);
    }
    for (double tol : {0.003, 0.01, 0.1}) {
      const Pace p = reducePaced(v, frames, comps, tol);
      EXPECT_EQ(p.keys.front(), 0u);
      EXPECT_EQ(p.keys.back(), frames - 1);
      for (std::size_t f = 1; f < frames; ++f) EXPECT_GT(p.place[f], p.place[f - 1]) << f;
      for (std::size_t k : p.keys) EXPECT_EQ(p.place[k], static_cast<double>(k));
      EXPECT_LE(worstPacedError(v, comps, p.keys, p.place), tol + 1e-6) << tol;
    }
  }
}

TEST(Reduce, Rotations) {
  // A steady turn about Y: slerp between the ends is exact, so two keys.
  std::vector<float> q;
  for (int f = 0; f < 50; ++f) {
    double a = 0.02 * f;
    q.insert(q.end(), {0, static_cast<float>(std::sin(a / 2)), 0, static_cast<float>(std::cos(a / 2))});
  }
  EXPECT_EQ(reduceRotations(q, 50, 1e-5), (std::vector<std::size_t>{0, 49}));
  // Turn then stop at frame 25: the corner is kept.
  std::vector<float> r;
  for (int f = 0; f < 50; ++f) {
    double a = 0.02 * std::min(f, 25);
    r.insert(r.end(), {0, static_cast<float>(std::sin(a / 2)), 0, static_cast<float>(std::cos(a / 2))});
  }
  EXPECT_EQ(reduceRotations(r, 50, 1e-5), (std::vector<std::size_t>{0, 25, 49}));
  // The tolerance is an angle of rotation (not of the quaternions, which is half of it): a bump
  // of 0.001 rad at the middle frame is 0.001 rad away from the straight line between the ends.
  std::vector<float> b;
  for (double a : {0.0, 0.001, 0.0}) b.insert(b.end(), {0, static_cast<float>(std::sin(a / 2)), 0, static_cast<float>(std::cos(a / 2))});
  EXPECT_EQ(reduceRotations(b, 3, 0.0008), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(reduceRotations(b, 3, 0.0012), (std::vector<std::size_t>{0, 2}));
}

TEST(Interpolators, LinearOrientationAndTime) {
  // Clause 4.6.8: clamped outside the keys, linear inside.
  std::vector<float> key = {0, 0.5f, 1}, kv = {0, 10, 20, 30, 40, 40};
  EXPECT_EQ(interpolateLinear(key, kv, 2, -1), (std::vector<float>{0, 10}));
  EXPECT_EQ(interpolateLinear(key, kv, 2, 0.25f), (std::vector<float>{10, 20}));
  EXPECT_EQ(interpolateLinear(key, kv, 2, 0.75f), (std::vector<float>{30, 35}));  // halfway from (20,30) to (40,40)
  EXPECT_EQ(interpolateLinear(key, kv, 2, 2), (std::vector<float>{40, 40}));
  // Halfway between 0 and 90 degrees about Z: 45 degrees.
  auto r = interpolateOrientation({0, 1}, {0, 0, 1, 0, 0, 0, 1, 1.5707963f}, 0.5f);
  EXPECT_NEAR(r[2], 1, 1e-6);
  EXPECT_NEAR(r[3], 0.785398f, 1e-6);
  // The shortest arc: from +170 to -170 degrees goes through 180.
  auto s = interpolateOrientation({0, 1}, {0, 0, 1, 2.9670597f, 0, 0, 1, -2.9670597f}, 0.5f);
  EXPECT_NEAR(std::fabs(s[3]), 3.1415927f, 1e-5);
  // TimeSensor (clause 6.50): cycle 2 s, started at 1 s.
  EXPECT_EQ(timeSensorFraction(0.5, 1, 2, true), 0.0f);
  EXPECT_FLOAT_EQ(timeSensorFraction(2.0, 1, 2, true), 0.5f);
  EXPECT_FLOAT_EQ(timeSensorFraction(3.0, 1, 2, true), 1.0f);  // a cycle's end gives 1
  EXPECT_FLOAT_EQ(timeSensorFraction(3.5, 1, 2, true), 0.25f);
  EXPECT_FLOAT_EQ(timeSensorFraction(4.0, 1, 2, false), 1.0f);  // not looping: stays at the end
}

}  // namespace
}  // namespace iface
