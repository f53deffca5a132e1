#include "iface/base/text.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cstring>
#include <cmath>
#include <limits>
#include <random>

namespace iface {
namespace {

TEST(Text, ShortestFloats) {
  EXPECT_EQ(formatFloat(0.1f), "0.1");
  EXPECT_EQ(formatFloat(1.0f), "1");
  EXPECT_EQ(formatFloat(-0.0f), "-0");
  EXPECT_EQ(formatFloat(0.785398f), "0.785398");
  EXPECT_EQ(formatFloat(1e-5f), "1e-05");
  EXPECT_EQ(formatDouble(0.1), "0.1");
}

TEST(Text, FloatsRoundTripExactly) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<std::uint32_t> bits;
  int checked = 0;
  while (checked < 20000) {
    std::uint32_t b = bits(rng);
    float f;
    std::memcpy(&f, &b, sizeof f);
    if (!std::isfinite(f)) continue;
    std::string s = formatFloat(f);
    float back = 0;
    auto r = std::from_chars(s.data(), s.data() + s.size(), back);
    ASSERT_EQ(r.ec, std::errc()) << s;
    std::uint32_t b2;
    std::memcpy(&b2, &back, sizeof b2);
    ASSERT_EQ(b, b2) << s;
    ++checked;
  }
}

TEST(Text, HexAndQuoting) {
  std::string s;
  appendHex(s, 0xff00ffu);
  EXPECT_EQ(s, "0xFF00FF");
  s.clear();
  appendQuoted(s, "a \"b\" \\ c");
  EXPECT_EQ(s, "\"a \\\"b\\\" \\\\ c\"");
  s.clear();
  appendJsonString(s, "x\n\"y\"\t\x01");
  EXPECT_EQ(s, "\"x\\n\\\"y\\\"\\t\\u0001\"");
}

}  // namespace
}  // namespace iface
