#include "parsers/vrml97/lexer.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace iface::vrml97 {
namespace {

TEST(CharClasses, AnnexAIdRules) {
  EXPECT_TRUE(isIdFirst('a'));
  EXPECT_TRUE(isIdFirst('_'));
  EXPECT_TRUE(isIdFirst(static_cast<char>(0xC3)));  // UTF-8 lead byte
  EXPECT_FALSE(isIdFirst('1'));
  EXPECT_FALSE(isIdFirst('-'));
  EXPECT_FALSE(isIdFirst('+'));
  EXPECT_FALSE(isIdFirst('.'));
  EXPECT_TRUE(isIdRest('1'));
  EXPECT_TRUE(isIdRest('-'));  // FROM-NODE is one Id
  EXPECT_TRUE(isIdRest('+'));
  EXPECT_FALSE(isIdRest('.'));  // ROUTE A.b splits at the period
  EXPECT_FALSE(isIdRest(','));
  EXPECT_TRUE(isWs(','));       // commas are white space (A.1)
  EXPECT_FALSE(isIdRest('#'));
}

TEST(LineTracker, LinesAndUtf8Columns) {
  std::string s = "ab\ncd\r\nef\rgh \xC3\xA9x";
  LineTracker t(s.data(), s.data() + s.size(), 0);
  EXPECT_EQ(t.at(s.data()).line, 1u);
  EXPECT_EQ(t.at(s.data() + 1).col, 2u);
  SourceLoc c = t.at(s.data() + 3);  // 'c'
  EXPECT_EQ(c.line, 2u);
  EXPECT_EQ(c.col, 1u);
  SourceLoc e = t.at(s.data() + 7);  // 'e' after CRLF
  EXPECT_EQ(e.line, 3u);
  EXPECT_EQ(e.col, 1u);
  SourceLoc g = t.at(s.data() + 10);  // 'g' after a lone CR
  EXPECT_EQ(g.line, 4u);
  EXPECT_EQ(g.col, 1u);
  SourceLoc x = t.at(s.data() + s.size() - 1);  // 'x' after a two-byte code point
  EXPECT_EQ(x.line, 4u);
  EXPECT_EQ(x.col, 5u);
  // Going backwards rescans and still agrees.
  SourceLoc d = t.at(s.data() + 4);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.col, 2u);
}

}  // namespace
}  // namespace iface::vrml97

namespace iface::vrml97 {
namespace {

// The vectorised counters against plain loops over random text (a second implementation).
TEST(Counters, MatchPlainLoops) {
  std::mt19937 rng(42);
  const char alphabet[] = " \t\r\n,0123456789.-e#[]abc";
  for (int round = 0; round < 200; ++round) {
    std::string s(rng() % 300, ' ');
    for (char& c : s) c = alphabet[rng() % (sizeof alphabet - 1)];
    std::size_t nl = 0, tokens = 0;
    bool prev_ws = true;
    for (char c : s) {
      nl += c == '\n';
      bool ws = c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',';
      tokens += prev_ws && !ws;
      prev_ws = ws;
    }
    EXPECT_EQ(countByte(s.data(), s.data() + s.size(), '\n'), nl);
    EXPECT_EQ(countTokenStarts(s.data(), s.data() + s.size()), tokens);
  }
}

TEST(LineTracker, CrLfFastPathAgreesWithSlowPath) {
  std::string s = "ab\r\ncd\r\n\xC3\xA9" "f\r\n\r\nx";
  LineTracker t(s.data(), s.data() + s.size(), 0);
  SourceLoc f = t.at(s.data() + 10);  // 'f' after a two-byte code point on line 3
  EXPECT_EQ(f.line, 3u);
  EXPECT_EQ(f.col, 2u);
  SourceLoc x = t.at(s.data() + s.size() - 1);
  EXPECT_EQ(x.line, 5u);
  EXPECT_EQ(x.col, 1u);
}

}  // namespace
}  // namespace iface::vrml97
