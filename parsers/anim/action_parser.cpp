#include "parsers/anim/action_parser.h"

#include <optional>

#include "iface/anim/suggest.h"
#include "parsers/anim/lexer.h"

namespace iface::anim {

namespace {

using text::Lexer;
using text::Tok;
using text::Token;

class ActionParser {
 public:
  ActionParser(std::string_view src, const std::string& file_name, DiagnosticSink& sink)
      : sink_(sink), lex_(src, internFileName(file_name), sink, /*line_mode=*/false) {}

  std::vector<ActionDesc> run() {
    std::vector<ActionDesc> actions;
    ActionDesc* current = nullptr;
    bool warned_orphans = false;
    while (!lex_.peek().is(Tok::kEnd)) {
      if (sink_.tooManyErrors()) break;
      const Token& t = lex_.peek();
      if (t.isName("Action")) {
        Token kw = lex_.next();
        ActionDesc a;
        if (!parseActionHeader(kw, a)) {
          current = nullptr;
          skipToNextAction();
          continue;
        }
        actions.push_back(std::move(a));
        current = &actions.back();
        continue;
      }
      if (t.is(Tok::kName)) {
        Token name = lex_.next();
        std::optional<EntryDesc> entry = parseEntry(name);
        if (!current) {
          if (!warned_orphans)
            sink_.error(name.loc, "entry '" + std::string(name.text) +
                                      "' is outside an action: expected 'Action NAME Tin Tdur Tout' first");
          warned_orphans = true;
          continue;
        }
        if (entry) current->entries.push_back(std::move(*entry));
        continue;
      }
      Token bad = lex_.next();
      if (!bad.is(Tok::kBad))
        sink_.error(bad.loc, "expected an expression name or 'Action', found " + text::describe(bad));
    }
    return actions;
  }

 private:
  // A duration: a number or `inf`. Leaves a name that is not `inf` unread (it probably starts the
  // next entry).
  bool parseTime(double& out, SourceLoc& loc, const std::string& what) {
    const Token& t = lex_.peek();
    loc = t.loc;
    if (t.is(Tok::kNumber)) {
      out = lex_.next().number;
      return true;
    }
    if (t.isName("inf")) {
      lex_.next();
      out = kForever;
      return true;
    }
    if (t.is(Tok::kBad)) {  // reported by the lexer
      lex_.next();
      return false;
    }
    sink_.error(t.loc, "expected " + what + " (a duration in seconds or 'inf'), found " + text::describe(t));
    if (!t.is(Tok::kName) && !t.is(Tok::kEnd)) lex_.next();
    return false;
  }

  bool parseActionHeader(const Token& kw, ActionDesc& a) {
    const Token& t = lex_.peek();
    if (!t.is(Tok::kName) || t.text == "inf") {
      sink_.error(t.is(Tok::kEnd) ? kw.loc : t.loc,
                  "expected an action name after 'Action', found " + text::describe(t));
      return false;
    }
    Token name = lex_.next();
    a.name = std::string(name.text);
    a.loc = name.loc;
    const std::string of = " of action '" + a.name + "'";
    return parseTime(a.fade_in, a.time_locs[0], "Tin" + of) && parseTime(a.hold, a.time_locs[1], "Tdur" + of) &&
           parseTime(a.fade_out, a.time_locs[2], "Tout" + of);
  }

  // After a broken action header: skip to the next `Action` (its entries would be orphans).
  void skipToNextAction() {
    while (!lex_.peek().is(Tok::kEnd) && !lex_.peek().isName("Action")) lex_.next();
  }

  std::optional<EntryDesc> parseEntry(const Token& name) {
    EntryDesc e;
    e.expression = std::string(name.text);
    e.loc = name.loc;
    const std::string of = " of entry '" + e.expression + "'";
    double* times[4] = {&e.envelope.start, &e.envelope.fade_in, &e.envelope.hold, &e.envelope.fade_out};
    static constexpr const char* kNames[4] = {"Tst", "Tin", "Tdur", "Tout"};
    for (int k = 0; k < 4; ++k)
      if (!parseTime(*times[k], e.time_locs[static_cast<std::size_t>(k)], kNames[k] + of)) {
        // Times missing: when a curve follows, it and its parameters belong to this broken entry.
        skipNumbers();
        if (lex_.peek().is(Tok::kName) && curveFromName(lex_.peek().text)) {
          lex_.next();
          skipNumbers();
        }
        return std::nullopt;
      }

    const Token& c = lex_.peek();
    bool ok = true;
    if (!c.is(Tok::kName) || c.text == "Action") {
      sink_.error(c.loc,
                  "expected a curve name after the times of entry '" + e.expression + "', found " + text::describe(c));
      if (c.is(Tok::kName)) return std::nullopt;
      ok = false;
    } else {
      Token curve = lex_.next();
      e.curve.loc = curve.loc;
      if (auto kind = curveFromName(curve.text)) {
        e.curve.kind = *kind;
      } else {
        std::string list;
        for (std::string_view n : curveNames()) list += (list.empty() ? "" : ", ") + std::string(n);
        sink_.error(curve.loc, "unknown curve '" + std::string(curve.text) + "'" +
                                   didYouMean(curve.text, curveNames()) + "; the curves are " + list);
        ok = false;
      }
    }
    // The parameters: numbers up to the next name.
    for (;;) {
      const Token& p = lex_.peek();
      if (p.is(Tok::kNumber)) {
        Token num = lex_.next();
        e.curve.params.push_back(num.number);
        e.curve.param_locs.push_back(num.loc);
      } else if (p.is(Tok::kBad)) {
        lex_.next();
        ok = false;
      } else if (p.isName("inf")) {
        sink_.error(p.loc, "curve parameters must be finite; 'inf' is only for durations");
        lex_.next();
        ok = false;
      } else {
        break;
      }
    }
    if (!ok) return std::nullopt;
    return e;
  }

  void skipNumbers() {
    while (lex_.peek().is(Tok::kNumber) || lex_.peek().is(Tok::kBad) || lex_.peek().isName("inf")) lex_.next();
  }

  DiagnosticSink& sink_;
  Lexer lex_;
};

}  // namespace

std::vector<ActionDesc> parseActions(std::string_view src, const std::string& file_name, DiagnosticSink& sink) {
  return ActionParser(src, file_name, sink).run();
}

}  // namespace iface::anim
