#include "parsers/vrml97/lexer.h"

#include <gtest/gtest.h>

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
