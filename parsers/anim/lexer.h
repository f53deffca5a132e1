// The tokens shared by the animator's three text formats (actions, expression sets, scripts).
// Internal to parsers/anim.
//
// White space is spaces, tabs, line ends and commas; `#` starts a comment that runs to the end of
// the line. Numbers: [+-] digits [. digits] [(e|E) [+-] digits] (or starting with '.'); a '+' or '-'
// directly followed by a digit or '.' belongs to the number, otherwise it is an operator. Names:
// a letter, '_' or a non-ASCII byte, then letters, digits, '_' or non-ASCII bytes (case-sensitive).
// Strings: "..." on one line, with \" and \\ escapes. Lines end at LF, CR LF or CR; columns count
// UTF-8 code points from 1 (a tab is one column).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "iface/base/diagnostics.h"

namespace iface::anim::text {

enum class Tok : std::uint8_t {
  kEnd,
  kNewline,  // only in line mode
  kName,
  kNumber,
  kString,
  kLBracket,
  kRBracket,
  kEquals,
  kPlus,
  kMinus,
  kStar,
  kBad,  // a malformed number (already reported); parsers skip it quietly
};

struct Token {
  Tok kind = Tok::kEnd;
  std::string_view text;  // as written (strings: without the quotes, escapes not undone)
  SourceLoc loc;
  double number = 0.0;    // kNumber
  bool has_sign = false;  // kNumber written with a leading '+' or '-'
  bool is(Tok k) const { return kind == k; }
  bool isName(std::string_view s) const { return kind == Tok::kName && text == s; }
};

// How a token reads in "found ..." messages: 'text', "end of file", "end of line".
// Cap on the length of a name (action, expression, group). Unit: bytes.
inline constexpr std::size_t kMaxNameBytes = 256;
// At most the first 40 bytes of a token, with "..." when it was longer: what messages quote.
std::string clipped(std::string_view text);

std::string describe(const Token& t);

class Lexer {
 public:
  // `line_mode`: line ends are tokens (scripts, live commands). `first_line`: the number of the
  // text's first line (live commands arrive one line at a time).
  Lexer(std::string_view text, FileId file, DiagnosticSink& sink, bool line_mode, std::uint32_t first_line = 1);

  const Token& peek() {
    if (!has_peek_) {
      peek_ = scan();
      has_peek_ = true;
    }
    return peek_;
  }
  Token next() {
    Token t = peek();
    has_peek_ = false;
    return t;
  }
  // A path: a "string" or a run of non-blank characters up to white space or '#'. nullopt at the
  // end of the line. Precondition: nothing peeked.
  std::optional<Token> rawWord();
  // Skips to the end of the line (line mode: the newline token is not consumed).
  void skipLine();
  SourceLoc here() const { return {file_, line_, col_}; }

 private:
  Token scan();
  void bump();  // advances one byte, keeping line and column
  void skipBlanks();
  void report(SourceLoc loc, std::string msg) { sink_.error(loc, std::move(msg)); }

  std::string_view text_;
  std::size_t pos_ = 0;
  FileId file_;
  DiagnosticSink& sink_;
  bool line_mode_;
  std::uint32_t line_;
  std::uint32_t col_ = 1;
  Token peek_;
  bool has_peek_ = false;
};

}  // namespace iface::anim::text
