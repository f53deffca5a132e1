#include "parsers/anim/lexer.h"

#include <charconv>
#include <cmath>
#include <system_error>

#include "iface/base/text.h"

namespace iface::anim::text {

namespace {
bool isDigit(char c) {
  return c >= '0' && c <= '9';
}
bool isNameStart(char c) {
  auto u = static_cast<unsigned char>(c);
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || u >= 0x80;
}
bool isNameRest(char c) {
  return isNameStart(c) || isDigit(c);
}
bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == ',';
}
}  // namespace

std::string clipped(std::string_view text) {
  constexpr std::size_t kShown = 40;  // bytes of a long token that a message quotes
  if (text.size() <= kShown) return std::string(text);
  return std::string(text.substr(0, kShown)) + "...";
}

std::string describe(const Token& t) {
  switch (t.kind) {
    case Tok::kEnd:
      return "end of file";
    case Tok::kNewline:
      return "end of line";
    case Tok::kString:
      return "\"" + clipped(t.text) + "\"";
    default:
      return "'" + clipped(t.text) + "'";
  }
}

Lexer::Lexer(std::string_view text, FileId file, DiagnosticSink& sink, bool line_mode, std::uint32_t first_line)
    : text_(text), file_(file), sink_(sink), line_mode_(line_mode), line_(first_line) {
  if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte-order mark
}

void Lexer::bump() {
  char c = text_[pos_++];
  if (c == '\n' || (c == '\r' && (pos_ >= text_.size() || text_[pos_] != '\n'))) {
    ++line_;
    col_ = 1;
  } else if (c == '\r') {
    // CR of a CR LF: the LF ends the line.
  } else if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) {
    ++col_;  // not a UTF-8 continuation byte: a new code point
  }
}

void Lexer::skipBlanks() {
  while (pos_ < text_.size()) {
    char c = text_[pos_];
    if (isBlank(c)) {
      bump();
    } else if (c == '#') {
      while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') bump();
    } else if ((c == '\n' || c == '\r') && !line_mode_) {
      bump();
    } else {
      break;
    }
  }
}

void Lexer::skipLine() {
  if (has_peek_) {
    // The peeked token's bytes are consumed already; a peeked line end is the line's end.
    if (peek_.is(Tok::kNewline) || peek_.is(Tok::kEnd)) return;
    has_peek_ = false;
  }
  while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') bump();
  if (!line_mode_ && pos_ < text_.size()) bump();
}

std::optional<Token> Lexer::rawWord() {
  skipBlanks();
  if (pos_ >= text_.size() || text_[pos_] == '\n' || text_[pos_] == '\r') return std::nullopt;
  Token t;
  t.kind = Tok::kString;
  t.loc = here();
  if (text_[pos_] == '"') return scan();
  std::size_t start = pos_;
  while (pos_ < text_.size() && !isBlank(text_[pos_]) && text_[pos_] != '\n' && text_[pos_] != '\r' &&
         text_[pos_] != '#')
    bump();
  t.text = text_.substr(start, pos_ - start);
  return t;
}

Token Lexer::scan() {
  for (;;) {
    skipBlanks();
    Token t;
    t.loc = here();
    if (pos_ >= text_.size()) {
      t.kind = Tok::kEnd;
      return t;
    }
    const std::size_t start = pos_;
    char c = text_[pos_];
    if (c == '\n' || c == '\r') {
      bump();
      t.kind = Tok::kNewline;
      t.text = text_.substr(start, pos_ - start);
      return t;
    }
    auto at = [&](std::size_t i) { return pos_ + i < text_.size() ? text_[pos_ + i] : '\0'; };
    bool sign = c == '+' || c == '-';
    std::size_t s = sign ? 1 : 0;
    if (isDigit(at(s)) || (at(s) == '.' && isDigit(at(s + 1)))) {
      for (std::size_t i = 0; i < s; ++i) bump();
      while (pos_ < text_.size() && isDigit(text_[pos_])) bump();
      if (pos_ < text_.size() && text_[pos_] == '.') {
        bump();
        while (pos_ < text_.size() && isDigit(text_[pos_])) bump();
      }
      if ((at(0) == 'e' || at(0) == 'E') && (isDigit(at(1)) || ((at(1) == '+' || at(1) == '-') && isDigit(at(2))))) {
        bump();
        if (text_[pos_] == '+' || text_[pos_] == '-') bump();
        while (pos_ < text_.size() && isDigit(text_[pos_])) bump();
      }
      bool malformed = false;
      while (pos_ < text_.size() && (isNameRest(text_[pos_]) || text_[pos_] == '.')) {
        malformed = true;
        bump();
      }
      t.text = text_.substr(start, pos_ - start);
      if (malformed) {
        report(t.loc, "malformed number '" + clipped(t.text) + "'");
        t.kind = Tok::kBad;
        return t;
      }
      std::string_view digits = t.text.substr(c == '+' ? 1 : 0);
      auto res = std::from_chars(digits.data(), digits.data() + digits.size(), t.number);
      if (res.ec == std::errc::result_out_of_range || !std::isfinite(t.number)) {
        report(t.loc, "number '" + clipped(t.text) + "' is out of range");
        t.kind = Tok::kBad;
        return t;
      }
      t.kind = Tok::kNumber;
      t.has_sign = sign;
      return t;
    }
    if (isNameStart(c)) {
      while (pos_ < text_.size() && isNameRest(text_[pos_])) bump();
      t.kind = Tok::kName;
      t.text = text_.substr(start, pos_ - start);
      if (t.text.size() > kMaxNameBytes) {
        // Every message would echo it and every "did you mean" would compare it.
        report(t.loc, "a name of " + std::to_string(t.text.size()) + " bytes ('" + clipped(t.text) +
                          "') is longer than the name length limit (" + std::to_string(kMaxNameBytes) + " bytes)");
        t.kind = Tok::kBad;
      }
      return t;
    }
    if (c == '"') {
      bump();
      std::size_t body = pos_;
      while (pos_ < text_.size() && text_[pos_] != '"' && text_[pos_] != '\n' && text_[pos_] != '\r') {
        if (text_[pos_] == '\\' && pos_ + 1 < text_.size() && text_[pos_ + 1] != '\n') bump();
        bump();
      }
      t.kind = Tok::kString;
      t.text = text_.substr(body, pos_ - body);
      if (pos_ < text_.size() && text_[pos_] == '"') {
        bump();
      } else {
        report(t.loc, "unterminated string");
      }
      return t;
    }
    Tok punct = Tok::kEnd;
    switch (c) {
      case '[':
        punct = Tok::kLBracket;
        break;
      case ']':
        punct = Tok::kRBracket;
        break;
      case '=':
        punct = Tok::kEquals;
        break;
      case '+':
        punct = Tok::kPlus;
        break;
      case '-':
        punct = Tok::kMinus;
        break;
      case '*':
        punct = Tok::kStar;
        break;
      default:
        break;
    }
    bump();
    if (punct != Tok::kEnd) {
      t.kind = punct;
      t.text = text_.substr(start, 1);
      return t;
    }
    // Anything else is reported and skipped (a whole UTF-8 sequence cannot get here: non-ASCII
    // bytes start names).
    auto u = static_cast<unsigned char>(c);
    if (u >= 0x21 && u < 0x7F) {
      report(t.loc, std::string("unexpected character '") + c + "'");
    } else {
      std::string hex;
      appendHex(hex, u);
      report(t.loc, "unexpected byte " + hex);
    }
  }
}

}  // namespace iface::anim::text
