// Character classes and position tracking for the VRML97 reader (Annex A.1, A.3 Id rules).
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// Counts the bytes equal to c in [a, b). SSE2 (part of every x86-64 CPU) does 16 bytes a step.
inline std::size_t countByte(const char* a, const char* b, char c) {
  std::size_t n = 0;
#if defined(__SSE2__)
  const __m128i needle = _mm_set1_epi8(c);
  while (b - a >= 16) {
    __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a));
    n += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, needle)))));
    a += 16;
  }
#endif
  for (; a < b; ++a) n += *a == c;
  return n;
}

// Counts the tokens in [a, b): bytes that are not white space (A.1, commas included) and follow
// white space or the start. Used to size number arrays before reading them.
inline std::size_t countTokenStarts(const char* a, const char* b) {
  std::size_t n = 0;
  unsigned prev_ws = 1;  // the byte before a counts as white space
#if defined(__SSE2__)
  const __m128i sp = _mm_set1_epi8(' '), tab = _mm_set1_epi8('\t'), cr = _mm_set1_epi8('\r'),
                lf = _mm_set1_epi8('\n'), comma = _mm_set1_epi8(',');
  while (b - a >= 16) {
    __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a));
    __m128i ws = _mm_or_si128(_mm_or_si128(_mm_cmpeq_epi8(v, sp), _mm_cmpeq_epi8(v, tab)),
                              _mm_or_si128(_mm_or_si128(_mm_cmpeq_epi8(v, cr), _mm_cmpeq_epi8(v, lf)),
                                           _mm_cmpeq_epi8(v, comma)));
    unsigned m = static_cast<unsigned>(_mm_movemask_epi8(ws));
    unsigned before = ((m << 1) | prev_ws) & 0xFFFFu;  // bit i: byte i-1 is white space
    n += static_cast<std::size_t>(__builtin_popcount(~m & before & 0xFFFFu));
    prev_ws = (m >> 15) & 1u;
    a += 16;
  }
#endif
  for (; a < b; ++a) {
    unsigned ws = isWs(*a) ? 1u : 0u;
    n += prev_ws & (ws ^ 1u);
    prev_ws = ws;
  }
  return n;
}

// Turns byte positions into line:column. Queries come in increasing order while parsing, so each
// one only looks at the bytes since the previous query; a query behind the last one rescans from
// the start (only diagnostics do that). Lines end at LF, CR LF or a lone CR; columns count UTF-8
// code points from 1.
class LineTracker {
 public:
  LineTracker(const char* begin, const char* end, FileId file) : begin_(begin), end_(end), file_(file) {
    // Files without lone CRs (nearly all) take the fast path: count LFs, then code points on the
    // last line only.
    lone_cr_ = false;
    for (const char* q = begin; (q = static_cast<const char*>(std::memchr(q, '\r', static_cast<std::size_t>(end - q))));
         ++q) {
      if (q + 1 >= end || q[1] != '\n') {
        lone_cr_ = true;
        break;
      }
    }
    reset();
  }

  SourceLoc at(const char* p) {
    if (p < pos_) reset();
    if (p > end_) p = end_;
    if (!lone_cr_) {
      std::size_t nl = countByte(pos_, p, '\n');
      if (nl) {
        line_ += static_cast<std::uint32_t>(nl);
        const char* last = p;
        while (last > pos_ && last[-1] != '\n') --last;
        col_ = 1;
        pos_ = last;
      }
      col_ += countCodePoints(pos_, p);
      pos_ = p;
      return SourceLoc{file_, line_, col_};
    }
    while (pos_ < p) {
      const char* stop = pos_;
      while (stop < p && *stop != '\n' && *stop != '\r') ++stop;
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
  bool lone_cr_ = false;
  const char* pos_ = nullptr;
  std::uint32_t line_ = 1;
  std::uint32_t col_ = 1;
};

}  // namespace iface::vrml97
