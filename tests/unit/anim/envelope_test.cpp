// The envelope of paper figure 5 at each of its edges, worked out by hand.
#include "iface/anim/envelope.h"

#include <gtest/gtest.h>

namespace iface::anim {
namespace {

TEST(Envelope, EveryEdge) {
  const Envelope e{1.0, 2.0, 3.0, 4.0};  // Tst 1, Tin 2, Tdur 3, Tout 4
  EXPECT_EQ(e.level(0.0), 0.0);          // before Tst: 0 whatever the curve
  EXPECT_EQ(e.level(0.999), 0.0);
  EXPECT_EQ(e.level(1.0), 0.0);   // at Tst: the fade in starts from 0
  EXPECT_EQ(e.level(2.0), 0.5);   // (2 - 1) / 2
  EXPECT_EQ(e.level(3.0), 1.0);   // Tst + Tin: fully on
  EXPECT_EQ(e.level(4.5), 1.0);   // hold
  EXPECT_EQ(e.level(6.0), 1.0);   // end of the hold (Tst + Tin + Tdur): the fade out starts from 1
  EXPECT_EQ(e.level(7.0), 0.75);  // 1 - (7 - 6) / 4
  EXPECT_EQ(e.level(8.0), 0.5);   // 1 - 2 / 4
  EXPECT_EQ(e.level(10.0), 0.0);  // end of the fade out
  EXPECT_EQ(e.level(50.0), 0.0);
  EXPECT_EQ(e.fadeOutStart(), 6.0);
  EXPECT_EQ(e.end(), 10.0);
}

TEST(Envelope, ZeroFadesAreStepsTakenAtTheEdge) {
  const Envelope blink{3.0, 0.0, 2.5, 2.0};  // the Sneeze's blink
  EXPECT_EQ(blink.level(2.999), 0.0);
  EXPECT_EQ(blink.level(3.0), 1.0);  // Tin = 0: on at Tst
  EXPECT_EQ(blink.level(5.5), 1.0);  // end of hold
  EXPECT_EQ(blink.level(6.5), 0.5);  // 1 - (6.5 - 5.5) / 2
  EXPECT_EQ(blink.level(7.5), 0.0);
  const Envelope step{0.0, 0.0, 1.0, 0.0};
  EXPECT_EQ(step.level(0.0), 1.0);
  EXPECT_EQ(step.level(0.999), 1.0);
  EXPECT_EQ(step.level(1.0), 0.0);  // Tout = 0: off at the end of the hold
  const Envelope nothing{2.0, 0.0, 0.0, 0.0};
  EXPECT_EQ(nothing.level(2.0), 0.0);
}

TEST(Envelope, InfiniteHoldNeverFadesOut) {
  const Envelope e{0.5, 1.0, kForever, 3.0};
  EXPECT_EQ(e.level(1.0), 0.5);  // (1 - 0.5) / 1
  EXPECT_EQ(e.level(1.5), 1.0);
  EXPECT_EQ(e.level(1e12), 1.0);
  EXPECT_EQ(e.fadeOutStart(), kForever);
  EXPECT_EQ(e.end(), kForever);
}

}  // namespace
}  // namespace iface::anim
