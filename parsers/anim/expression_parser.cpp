#include "parsers/anim/expression_parser.h"

#include "parsers/anim/lexer.h"

namespace iface::anim {

namespace {

using text::Lexer;
using text::Tok;
using text::Token;

class SetParser {
 public:
  SetParser(std::string_view src, const std::string& file_name, DiagnosticSink& sink)
      : sink_(sink), lex_(src, internFileName(file_name), sink, /*line_mode=*/false) {}

  ExpressionSetDesc run() {
    ExpressionSetDesc set;
    while (!lex_.peek().is(Tok::kEnd) && !sink_.tooManyErrors()) {
      Token t = lex_.next();
      if (!t.is(Tok::kName)) {
        if (!t.is(Tok::kBad)) sink_.error(t.loc, "expected an expression name, found " + text::describe(t));
        skipToName();
        continue;
      }
      NamedExpressionDesc e;
      e.name = std::string(t.text);
      e.loc = t.loc;
      const Token& op = lex_.peek();
      bool ok;
      if (op.is(Tok::kLBracket)) {
        ok = parseArray(e);
      } else if (op.is(Tok::kEquals)) {
        lex_.next();
        e.is_sum = true;
        ok = parseSum(e);
      } else {
        sink_.error(op.loc, "expected '[' or '=' after expression name '" + e.name + "', found " + text::describe(op));
        if (!op.is(Tok::kName)) lex_.next();
        skipToName();
        continue;
      }
      if (ok) set.expressions.push_back(std::move(e));
    }
    return set;
  }

 private:
  void skipToName() {
    while (!lex_.peek().is(Tok::kEnd) && !lex_.peek().is(Tok::kName)) lex_.next();
  }

  bool parseArray(NamedExpressionDesc& e) {
    Token open = lex_.next();
    e.weights_loc = open.loc;
    bool ok = true;
    for (;;) {
      const Token& t = lex_.peek();
      if (t.is(Tok::kNumber)) {
        e.weights.push_back(lex_.next().number);
      } else if (t.is(Tok::kBad)) {
        lex_.next();
        ok = false;
      } else if (t.is(Tok::kRBracket)) {
        lex_.next();
        return ok;
      } else {
        // A name probably starts the next definition: report the missing ']' and resume there.
        sink_.error(t.loc, "expected a number or ']' in the weights of '" + e.name + "', found " + text::describe(t));
        if (!t.is(Tok::kName) && !t.is(Tok::kEnd)) {
          lex_.next();
          skipToName();
        }
        return false;
      }
    }
  }

  bool parseSum(NamedExpressionDesc& e) {
    bool ok = true;
    bool first = true;
    for (;;) {
      double sign = 1.0;
      const Token& t = lex_.peek();
      bool signed_number = t.is(Tok::kNumber) && t.has_sign;
      if (!first) {
        // Another term follows only after '+', '-' or a signed number ("a -0.5*b").
        if (t.is(Tok::kPlus) || t.is(Tok::kMinus)) {
          sign = t.is(Tok::kMinus) ? -1.0 : 1.0;
          lex_.next();
        } else if (!signed_number) {
          return ok;
        }
      } else if (t.is(Tok::kPlus) || t.is(Tok::kMinus)) {
        sign = t.is(Tok::kMinus) ? -1.0 : 1.0;
        lex_.next();
      }
      first = false;
      // A broken term has consumed what it could; the sum goes on if a '+' or '-' follows.
      if (!parseTerm(e, sign)) ok = false;
    }
  }

  bool parseTerm(NamedExpressionDesc& e, double sign) {
    ExpressionTermDesc term;
    const Token& t = lex_.peek();
    if (t.is(Tok::kNumber)) {
      term.coefficient = sign * lex_.next().number;
      if (!lex_.peek().is(Tok::kStar)) {
        sink_.error(lex_.peek().loc, "expected '*' after the coefficient in the definition of '" + e.name +
                                         "', found " + text::describe(lex_.peek()));
        if (lex_.peek().is(Tok::kName)) lex_.next();  // a forgotten '*': the name belongs to this term
        return false;
      }
      lex_.next();
      const Token& n = lex_.peek();
      if (!n.is(Tok::kName)) {
        sink_.error(n.loc, "expected an expression name after '*' in the definition of '" + e.name + "', found " +
                               text::describe(n));
        return false;
      }
      Token name = lex_.next();
      term.name = std::string(name.text);
      term.loc = name.loc;
    } else if (t.is(Tok::kName)) {
      Token name = lex_.next();
      term.name = std::string(name.text);
      term.loc = name.loc;
      term.coefficient = sign;
      if (lex_.peek().is(Tok::kStar)) {
        lex_.next();
        const Token& n = lex_.peek();
        if (!n.is(Tok::kNumber)) {
          sink_.error(n.loc,
                      "expected a number after '*' in the definition of '" + e.name + "', found " + text::describe(n));
          return false;
        }
        term.coefficient *= lex_.next().number;
      }
    } else {
      if (!t.is(Tok::kBad))
        sink_.error(t.loc, "expected a term (NAME or NUMBER*NAME) in the definition of '" + e.name + "', found " +
                               text::describe(t));
      else
        lex_.next();
      return false;
    }
    e.terms.push_back(std::move(term));
    return true;
  }

  DiagnosticSink& sink_;
  Lexer lex_;
};

}  // namespace

ExpressionSetDesc parseExpressionSet(std::string_view src, const std::string& file_name, DiagnosticSink& sink) {
  return SetParser(src, file_name, sink).run();
}

}  // namespace iface::anim
