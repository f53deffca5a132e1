// Character classes and position tracking for the VRML97 reader (Annex A.1, A.3 Id rules).
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#include "iface/base/diagnostics.h"

namespace iface::vrml97 {

enum CharClass : std::uint8_t {
  kWs = 1,        // white space: space, tab, CR, LF, and comma (A.1: commas are white space)
  kIdFirst = 2,   // may start an Id (A.3 IdFirstChar)
  kIdRest = 4,    // may continue an Id (A.3 IdRestChars)
  kDelim = 8,     // ends a number or an Id: white space, comma, brackets, braces, '#', '"', '.'
  kNumStart = 16, // may start a number: digit, '+', '-', '.'
};

struct CharTable {
  std::array<std::uint8_t, 256> c{};
  constexpr CharTable() {
    for (int i = 0; i < 256; ++i) {
      std::uint8_t v = 0;
      bool ws = i == ' ' || i == '\t' || i == '\r' || i == '\n' || i == ',';
      if (ws) v |= kWs;
      // A.3: IdRestChars excludes 0x0-0x20, 0x22, 0x23, 0x27, 0x2c, 0x2e, 0x5b, 0x5c, 0x5d, 0x7b, 0x7d, 0x7f.
      bool rest = !(i <= 0x20 || i == 0x22 || i == 0x23 || i == 0x27 || i == 0x2c || i == 0x2e || i == 0x5b ||
                    i == 0x5c || i == 0x5d || i == 0x7b || i == 0x7d || i == 0x7f);
      // IdFirstChar additionally excludes digits, '+' and '-'.
      bool first = rest && !(i >= 0x30 && i <= 0x39) && i != 0x2b && i != 0x2d;
      if (rest) v |= kIdRest;
      if (first) v |= kIdFirst;
      if (ws || i == '[' || i == ']' || i == '{' || i == '}' || i == '#' || i == '"' || i == 0 || i == '\'')
        v |= kDelim;
      if ((i >= '0' && i <= '9') || i == '+' || i == '-' || i == '.') v |= kNumStart;
      // Other control characters are treated as white space for robustness (they are reported).
      c[i] = v;
    }
  }
};
inline constexpr CharTable kChars{};

inline bool isWs(char ch) { return kChars.c[static_cast<unsigned char>(ch)] & kWs; }
inline bool isIdFirst(char ch) { return kChars.c[static_cast<unsigned char>(ch)] & kIdFirst; }
inline bool isIdRest(char ch) { return kChars.c[static_cast<unsigned char>(ch)] & kIdRest; }
inline bool isDelim(char ch) { return kChars.c[static_cast<unsigned char>(ch)] & kDelim; }
inline bool isNumStart(char ch) { return kChars.c[static_cast<unsigned char>(ch)] & kNumStart; }

// Turns byte positions into line:column. Queries come in increasing order while parsing, so each
// one only scans the bytes since the previous query; a query behind the last one rescans from the
// start (only diagnostics do that). Lines end at LF, CR LF or a lone CR; columns count UTF-8 code
// points from 1.
class LineTracker {
 public:
  LineTracker(const char* begin, const char* end, FileId file) : begin_(begin), end_(end), file_(file) {
    reset();
  }

  SourceLoc at(const char* p) {
    if (p < pos_) reset();
    if (p > end_) p = end_;
    while (pos_ < p) {
      const void* nl = std::memchr(pos_, '\n', static_cast<std::size_t>(p - pos_));
      const char* stop = nl ? static_cast<const char*>(nl) : p;
      // Lone CRs are line ends too (rare: old Mac files); handle them in the slow loop.
      const void* cr = std::memchr(pos_, '\r', static_cast<std::size_t>(stop - pos_));
      if (cr) stop = static_cast<const char*>(cr);
      col_ += countCodePoints(pos_, stop);
      pos_ = stop;
      if (pos_ == p) break;
      if (*pos_ == '\n') {
        ++line_;
        col_ = 1;
        ++pos_;
      } else {  // '\r'
        ++pos_;
        if (pos_ < end_ && *pos_ == '\n') {
          if (pos_ == p) {  // between CR and LF: still on the CR's line
            ++col_;
            break;
          }
          ++pos_;
        }
        ++line_;
        col_ = 1;
      }
    }
    return SourceLoc{file_, line_, col_};
  }

 private:
  static std::uint32_t countCodePoints(const char* a, const char* b) {
    std::uint32_t n = 0;
    for (; a < b; ++a) n += (static_cast<unsigned char>(*a) & 0xC0) != 0x80;
    return n;
  }
  void reset() {
    pos_ = begin_;
    line_ = 1;
    col_ = 1;
  }
  const char* begin_;
  const char* end_;
  FileId file_;
  const char* pos_ = nullptr;
  std::uint32_t line_ = 1;
  std::uint32_t col_ = 1;
};

}  // namespace iface::vrml97
