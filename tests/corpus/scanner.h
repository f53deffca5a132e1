// An independent scanner of VRML text for the corpus tests (not the parser): where node types are
// written, found by the characters alone.
#pragma once

#include <set>
#include <string>

namespace iface::test {

// An independent scanner (not the parser): the line:column of every identifier in `names` that
// is followed by '{', outside comments and strings. Columns count UTF-8 code points from 1.
inline std::set<std::string> scanNodePositions(const std::string& text, const std::set<std::string>& names) {
  std::set<std::string> out;
  std::size_t i = 0, n = text.size();
  if (n >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;
  std::size_t line = 1, line_start = i;
  auto col = [&](std::size_t pos) {
    std::size_t c = 1;
    for (std::size_t k = line_start; k < pos; ++k) c += (static_cast<unsigned char>(text[k]) & 0xC0) != 0x80;
    return c;
  };
  auto isIdChar = [](unsigned char c) {
    return !(c <= 0x20 || c == '"' || c == '#' || c == '\'' || c == ',' || c == '.' || c == '[' || c == '\\' ||
             c == ']' || c == '{' || c == '}' || c == 0x7f);
  };
  while (i < n) {
    char c = text[i];
    if (c == '\n') {
      ++line;
      line_start = ++i;
    } else if (c == '#') {
      while (i < n && text[i] != '\n') ++i;
    } else if (c == '"') {
      ++i;
      while (i < n && text[i] != '"') {
        if (text[i] == '\\') {
          ++i;
        } else if (text[i] == '\n') {
          ++line;
          line_start = i + 1;
        }
        ++i;
      }
      ++i;
    } else if (isIdChar(static_cast<unsigned char>(c))) {
      std::size_t s = i;
      while (i < n && isIdChar(static_cast<unsigned char>(text[i]))) ++i;
      std::string id = text.substr(s, i - s);
      std::size_t j = i;
      while (j < n && (text[j] == ' ' || text[j] == '\t' || text[j] == '\r' || text[j] == '\n' || text[j] == ','))
        ++j;
      if (names.count(id) && j < n && text[j] == '{') out.insert(std::to_string(line) + ":" + std::to_string(col(s)));
    } else {
      ++i;
    }
  }
  return out;
}

}  // namespace iface::test
