#include "parsers/anim/script_parser.h"

#include <charconv>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "iface/base/text.h"
#include "parsers/anim/lexer.h"

namespace iface::anim {

namespace {

using text::Lexer;
using text::Tok;
using text::Token;

// Shared between a file and the files it includes.
struct Context {
  DiagnosticSink& sink;
  const IncludeReader& reader;
  ScriptDesc& out;
  std::unordered_map<std::string, FileId> group_file;  // group name -> file that declared it first
  std::vector<std::string> stack;                      // the files being read, outermost first
  std::size_t includes = 0;                            // includes read so far (all files)
  bool command_limit_reported = false;
};

// A path relative to the directory of the file that names it (absolute paths stay as they are).
std::string resolveBeside(const std::string& path, const std::string& file) {
  if (path.empty() || path[0] == '/') return path;
  std::size_t slash = file.find_last_of('/');
  return slash == std::string::npos ? path : file.substr(0, slash + 1) + path;
}

class ScriptParser {
 public:
  ScriptParser(Context& ctx, std::string_view src, const std::string& file_name, bool live, std::uint32_t first_line,
               TimeBase base, double offset, bool top_level)
      : ctx_(ctx),
        sink_(ctx.sink),
        file_name_(file_name),
        file_(internFileName(file_name)),
        lex_(src, file_, ctx.sink, /*line_mode=*/true, first_line),
        live_(live),
        base_(base),
        offset_(offset),
        top_level_(top_level) {}

  void run() {
    while (!lex_.peek().is(Tok::kEnd) && !sink_.tooManyErrors()) {
      const Token& t = lex_.peek();
      if (t.is(Tok::kNewline)) {
        lex_.next();
        continue;
      }
      if (statement()) {
        const Token& rest = lex_.peek();
        if (!rest.is(Tok::kNewline) && !rest.is(Tok::kEnd)) {
          sink_.error(rest.loc, "unexpected " + text::describe(rest) + " after the statement");
          lex_.skipLine();
        }
      } else {
        lex_.skipLine();
      }
    }
  }

 private:
  static bool isCommandWord(std::string_view w) {
    return w == "start" || w == "stop" || w == "alpha" || w == "order" || w == "speed" || w == "include";
  }

  bool error(SourceLoc loc, std::string msg) {
    sink_.error(loc, std::move(msg));
    return false;
  }

  bool expectName(Token& out, const std::string& what) {
    const Token& t = lex_.peek();
    if (!t.is(Tok::kName)) return error(t.loc, "expected " + what + ", found " + text::describe(t));
    out = lex_.next();
    return true;
  }

  bool expectNumber(double& value, SourceLoc& loc, const std::string& what) {
    const Token& t = lex_.peek();
    loc = t.loc;
    if (t.is(Tok::kBad)) {
      lex_.next();
      return false;
    }
    if (!t.is(Tok::kNumber)) return error(t.loc, "expected " + what + ", found " + text::describe(t));
    value = lex_.next().number;
    return true;
  }

  bool expectKeyword(std::string_view kw, const std::string& context) {
    const Token& t = lex_.peek();
    if (!t.isName(kw))
      return error(t.loc, "expected '" + std::string(kw) + "' " + context + ", found " + text::describe(t));
    lex_.next();
    return true;
  }

  // Returns false when the statement was broken (already reported); the caller skips the line.
  bool statement() {
    Token first = lex_.next();
    if (first.is(Tok::kBad)) return false;
    if (!first.is(Tok::kName))
      return error(first.loc, std::string(live_ ? "expected a command" : "expected a statement") +
                                  " ('group', 'at', 'seed', 'end' or 'include'), found " + text::describe(first));
    if (first.text == "group") return groupDecl(first);
    if (first.text == "seed") return seedDecl(first);
    if (first.text == "end") return endDecl(first);
    if (first.text == "at") return atStatement(first);
    if (first.text == "include") return command(first, live_ ? TimeBase::kNow : base_, live_ ? 0.0 : offset_);
    if (live_ && isCommandWord(first.text)) return command(first, TimeBase::kNow, 0.0);
    return error(first.loc, "unknown statement '" + std::string(first.text) +
                                "': expected 'group', 'at', 'seed', "
                                "'end' or 'include'" +
                                (live_ ? " (or a command: start, stop, alpha, order, speed)" : ""));
  }

  bool groupDecl(const Token&) {
    GroupDesc g;
    Token name;
    if (!expectName(name, "a group name after 'group'")) return false;
    g.name = std::string(name.text);
    g.loc = name.loc;
    if (!expectKeyword("alpha", "after the group name")) return false;
    if (!expectNumber(g.alpha, g.alpha_loc, "the group's alpha (0 opaque to 1 transparent)")) return false;
    auto [it, inserted] = ctx_.group_file.emplace(g.name, file_);
    if (!inserted && it->second != file_) {
      // Declared by another file of the same scene: the first declaration stands.
      for (const GroupDesc& prev : ctx_.out.groups)
        if (prev.name == g.name && prev.alpha != g.alpha)
          sink_.warning(g.loc, "group '" + g.name + "' is already declared with alpha " + formatDouble(prev.alpha) +
                                   " in " + fileName(it->second) + "; this declaration (alpha " +
                                   formatDouble(g.alpha) + ") is ignored");
      return true;
    }
    ctx_.out.groups.push_back(std::move(g));  // a repeat in the same file is reported by compileScript
    return true;
  }

  bool seedDecl(const Token& kw) {
    const Token& t = lex_.peek();
    if (live_) return error(kw.loc, "'seed' is only valid in a script, not in live commands");
    std::uint64_t seed = 0;
    if (!t.is(Tok::kNumber) || t.has_sign ||
        std::from_chars(t.text.data(), t.text.data() + t.text.size(), seed).ptr != t.text.data() + t.text.size())
      return error(t.loc, "expected an unsigned integer after 'seed', found " + text::describe(t));
    lex_.next();
    if (top_level_) ctx_.out.seed = seed;
    return true;
  }

  bool endDecl(const Token& kw) {
    if (live_) return error(kw.loc, "'end' is only valid in a script, not in live commands");
    double end = 0;
    SourceLoc loc;
    if (!expectNumber(end, loc, "the scene's length in seconds after 'end'")) return false;
    if (end < 0) return error(loc, "the scene's end must not be negative, found " + formatDouble(end));
    if (!(end <= kMaxSceneSeconds))
      return error(loc, "the scene's end " + formatDouble(end) + " s is past the scene length limit (" +
                            formatDouble(kMaxSceneSeconds) + " s, a day)");
    if (top_level_) {
      ctx_.out.end = end;
      ctx_.out.end_loc = loc;
    }
    return true;
  }

  bool atStatement(const Token&) {
    const Token& t = lex_.peek();
    TimeBase base = base_;
    double time = 0;
    if (t.isName("now")) {
      if (!live_) return error(t.loc, "'now' is only valid in live commands; a script's times count from its start");
      lex_.next();
      base = TimeBase::kNow;
    } else {
      bool relative = false;
      if (t.is(Tok::kPlus)) {
        lex_.next();
        relative = true;
      } else if (t.is(Tok::kNumber) && t.has_sign && t.text[0] == '+') {
        relative = true;
      }
      double v = 0;
      SourceLoc loc;
      if (!expectNumber(v, loc, "a time after 'at' (seconds, +seconds" + std::string(live_ ? " or 'now')" : ")")))
        return false;
      if (v < 0) return error(loc, "a command's time must not be negative, found " + formatDouble(v));
      if (!(v <= kMaxSceneSeconds))
        return error(loc, "a command's time " + formatDouble(v) + " s is past the scene length limit (" +
                              formatDouble(kMaxSceneSeconds) + " s, a day)");
      if (relative && live_) {
        base = TimeBase::kNow;  // live: +T counts from now
        time = v;
      } else {
        time = relative ? last_at_ + v : v;  // script: +T counts from the previous `at`
        last_at_ = time;
      }
    }
    Token word;
    if (!expectName(word, "a command (start, stop, alpha, order, speed, include)")) return false;
    if (!isCommandWord(word.text))
      return error(word.loc, "unknown command '" + std::string(word.text) +
                                 "': expected start, stop, alpha, order, speed or include");
    // Script times inside an included file are shifted by the include's time.
    return command(word, base, (base == base_ ? offset_ : 0.0) + time);
  }

  bool command(const Token& word, TimeBase base, double time) {
    // Relative times and include offsets add up: the sum is held to the same limit.
    if (!(time <= kMaxSceneSeconds))
      return error(word.loc, "this command's time " + formatDouble(time) + " s is past the scene length limit (" +
                                 formatDouble(kMaxSceneSeconds) + " s, a day)");
    CommandDesc c;
    c.base = base;
    c.time = time;
    c.loc = word.loc;
    if (word.text == "include") return include(word, base, time);
    Token name;
    if (word.text == "start") {
      c.kind = CommandKind::kStart;
      if (!expectName(name, "an action name after 'start'")) return false;
      c.action = std::string(name.text);
      c.action_loc = name.loc;
      if (!expectKeyword("in", "after the action name (start ACTION in GROUP)")) return false;
      if (!expectName(name, "a group name after 'in'")) return false;
      c.group = std::string(name.text);
      c.group_loc = name.loc;
      for (;;) {
        const Token& opt = lex_.peek();
        if (opt.isName("loop")) {
          lex_.next();
          c.loop = true;
        } else if (opt.isName("speed")) {
          lex_.next();
          if (!expectNumber(c.value, c.value_loc, "a speed after 'speed' (1 = normal)")) return false;
        } else if (opt.isName("sound")) {
          Token kw = lex_.next();
          std::optional<Token> path = lex_.rawWord();
          if (!path || path->text.empty()) return error(kw.loc, "expected a sound file after 'sound'");
          c.sound = resolveBeside(std::string(path->text), file_name_);
          c.sound_loc = path->loc;
        } else {
          break;
        }
      }
    } else if (word.text == "stop") {
      c.kind = CommandKind::kStop;
      if (!expectName(name, "an action name after 'stop'")) return false;
      c.action = std::string(name.text);
      c.action_loc = name.loc;
    } else if (word.text == "speed") {
      c.kind = CommandKind::kSpeed;
      if (!expectName(name, "an action name after 'speed'")) return false;
      c.action = std::string(name.text);
      c.action_loc = name.loc;
      if (!expectNumber(c.value, c.value_loc, "a speed (1 = normal)")) return false;
    } else if (word.text == "alpha") {
      c.kind = CommandKind::kAlpha;
      if (!expectName(name, "a group name after 'alpha'")) return false;
      c.group = std::string(name.text);
      c.group_loc = name.loc;
      if (!expectNumber(c.value, c.value_loc, "an alpha (0 opaque to 1 transparent)")) return false;
      if (lex_.peek().isName("over")) {
        lex_.next();
        if (!expectNumber(c.over, c.over_loc, "a duration in seconds after 'over'")) return false;
      }
    } else {  // order
      c.kind = CommandKind::kOrder;
      while (lex_.peek().is(Tok::kName)) {
        Token g = lex_.next();
        c.groups.emplace_back(g.text);
        c.group_locs.push_back(g.loc);
      }
      if (c.groups.empty())
        return error(lex_.peek().loc, "expected group names after 'order', found " + text::describe(lex_.peek()));
    }
    if (ctx_.out.commands.size() >= kMaxScriptCommands) {
      if (ctx_.command_limit_reported) return false;
      ctx_.command_limit_reported = true;
      return error(c.loc, "more than " + std::to_string(kMaxScriptCommands) +
                              " commands in one script, includes expanded (the command count limit)");
    }
    ctx_.out.commands.push_back(std::move(c));
    return true;
  }

  bool include(const Token& word, TimeBase base, double time) {
    std::optional<Token> path = lex_.rawWord();
    if (!path || path->text.empty()) return error(word.loc, "expected a file name after 'include'");
    std::string p(path->text);
    if (!ctx_.reader) return error(path->loc, "'include' is not available here (no file reader)");
    if (ctx_.stack.size() >= static_cast<std::size_t>(kMaxIncludeDepth))
      return error(path->loc, "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " files");
    if (++ctx_.includes > kMaxIncludes)
      return error(path->loc, "more than " + std::to_string(kMaxIncludes) +
                                  " includes in one script, all files together (the include count limit)");
    Result<IncludedFile> file = ctx_.reader(p, file_name_);
    if (!file) return error(path->loc, "cannot include '" + p + "': " + file.error());
    for (const std::string& open : ctx_.stack)
      if (open == file->name) return error(path->loc, "include cycle: '" + file->name + "' is already being read");
    ctx_.stack.push_back(file->name);
    ScriptParser nested(ctx_, file->text, file->name, /*live=*/false, 1, base, time, /*top_level=*/false);
    nested.run();
    ctx_.stack.pop_back();
    return true;
  }

  Context& ctx_;
  DiagnosticSink& sink_;
  std::string file_name_;
  FileId file_;
  Lexer lex_;
  bool live_;
  TimeBase base_;  // what this file's plain times count from
  double offset_;  // added to this file's plain times (an include's time)
  bool top_level_;
  double last_at_ = 0.0;  // the previous `at` time of this file, for `+T`
};

}  // namespace

ScriptDesc parseScript(std::string_view src, const std::string& file_name, DiagnosticSink& sink,
                       const IncludeReader& reader) {
  ScriptDesc out;
  Context ctx{sink, reader, out, {}, {file_name}, 0, false};
  ScriptParser(ctx, src, file_name, /*live=*/false, 1, TimeBase::kStart, 0.0, /*top_level=*/true).run();
  return out;
}

ScriptDesc parseLiveCommand(std::string_view line, const std::string& source_name, std::uint32_t line_number,
                            DiagnosticSink& sink, const IncludeReader& reader) {
  ScriptDesc out;
  Context ctx{sink, reader, out, {}, {}, 0, false};
  ScriptParser(ctx, line, source_name, /*live=*/true, line_number, TimeBase::kStart, 0.0, /*top_level=*/true).run();
  return out;
}

}  // namespace iface::anim
