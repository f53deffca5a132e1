// VRML97 reader: a hand-written recursive-descent parser over Annex A (A.2 General, A.3 Nodes,
// A.4 Fields) with the semantic checks of clause 4 (DEF/USE 4.6.2, PROTO 4.8, EXTERNPROTO 4.9,
// ROUTE 4.10, Script 4.12 and 6.40) and of the node reference (clause 6: field types and the node
// classes each SFNode/MFNode field accepts).
//
// Speed: numbers in MF fields are read by a tight loop over std::from_chars with the array's size
// counted first, so large meshes are stored with no reallocation and no copy.
#include "parsers/vrml97/parser.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cctype>
#include <limits>
#include <optional>
#include <system_error>
#include <unordered_map>
#include <unordered_set>

#include "parsers/vrml1/vrml1.h"
#include "parsers/vrml97/extensions.h"
#include "parsers/vrml97/lexer.h"

namespace iface {

namespace {

using vrml97::isDelim;
using vrml97::isIdFirst;
using vrml97::isIdRest;
using vrml97::isNumStart;
using vrml97::isWs;

// State shared by the parse of one file and the files it pulls in (EXTERNPROTO, Inline).
struct LoadContext {
  ParseOptions opts;
  Scene* owner = nullptr;                          // the top-level scene: owns every external scene
  std::vector<std::string> open_files;             // canonical paths being parsed, outermost first
  std::unordered_map<std::string, Scene*> loaded;  // resource key (canonical path) -> parsed scene
  std::size_t nodes = 0;
  bool node_limit_reported = false;
  Resolver* resolver = nullptr;  // where url'd files come from; nullptr: no url is followed
};

// Clause 4.9.2 / Annex B: "urn:web3d:vrml97:node:NAME" names a built-in node type.
constexpr std::string_view kBuiltinUrn = "urn:web3d:vrml97:node:";

// The node name of a built-in urn, or "" for any other url.
std::string builtinUrnName(const ParsedUrl& u) {
  if (u.kind != ParsedUrl::Kind::kUrn || u.text.size() < kBuiltinUrn.size()) return "";
  for (std::size_t i = 0; i < kBuiltinUrn.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(u.text[i])) != kBuiltinUrn[i]) return "";
  return u.text.substr(kBuiltinUrn.size());
}

// One DEF/PROTO namespace: the file, a PROTO body, or a PROTO field's default value.
struct ScopeCtx {
  ScopeCtx* parent = nullptr;   // for PROTO type lookup (outer PROTOs are visible inside bodies)
  ProtoDecl* proto = nullptr;   // the PROTO whose body this is (for IS); nullptr elsewhere
  // A PROTO field's default value: its own DEFs stay inside it, but it may USE nodes DEF'd
  // before the PROTO in the enclosing scope (castle-engine and OpenVRML agree on both).
  ScopeCtx* use_fallback = nullptr;
  bool file_level = false;      // the file's own top-level scope
  std::unordered_map<std::string, Node*> defs;
  std::unordered_set<std::string> failed_defs;  // DEF names of nodes that failed to parse
  std::unordered_map<std::string, ProtoDecl*> protos;
};

int editDistance(std::string_view a, std::string_view b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      int sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string suggestion(std::string_view name, const std::vector<std::string_view>& candidates) {
  std::string_view best;
  int best_d = std::numeric_limits<int>::max();
  const std::size_t allowed_edits = std::max<std::size_t>(1, name.size() / 3);
  for (std::string_view c : candidates) {
    // Too far by length alone: skipped without the quadratic comparison (a 10 MB name).
    if ((name.size() > c.size() ? name.size() - c.size() : c.size() - name.size()) > allowed_edits) continue;
    int d = editDistance(name, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  // Suggest only close matches of names long enough for a typo to be recognisable.
  int allowed = std::max<int>(1, static_cast<int>(name.size()) / 3);
  if (name.size() < 3 || best.empty() || best_d > allowed) return "";
  return " (did you mean '" + std::string(best) + "'?)";
}

std::string typeLabel(const NodeType* t) {
  return t->proto ? (t->proto->is_extern ? "EXTERNPROTO " : "PROTO ") + t->name : t->name;
}

// "an X3D file" / "a VRML 1.0 file" when the text's header says so, else "". Files that an url names
// may be of another format; they are skipped with a warning instead of failing the parse.
std::string otherFormat(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  if (text.substr(0, 4) == "#X3D") return "an X3D file";
  if (text.substr(0, 10) == "#VRML V1.0") return "a VRML 1.0 file";
  if (text.substr(0, 5) == "<?xml" || text.substr(0, 4) == "<X3D") return "an X3D XML file";
  return "";
}

// Clause 4.8.3 (table 4.4): which PROTO interface access an IS in the body may name.
bool isAllowed(Access body, Access iface_access) {
  switch (body) {
    case Access::kExposedField: return true;
    case Access::kField: return iface_access == Access::kField;
    case Access::kEventIn: return iface_access == Access::kEventIn;
    case Access::kEventOut: return iface_access == Access::kEventOut;
  }
  return false;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& file_name, LoadContext& lc, Scene& scene, DiagnosticSink& sink)
      : begin_(text.data()), p_(text.data()), end_(text.data() + text.size()), file_name_(file_name),
        file_(internFileName(file_name)), lc_(lc), scene_(scene), sink_(sink),
        lines_(text.data(), text.data() + text.size(), file_) {
    scene_.file = file_;
  }

  void parseFile() {
    // UTF-8 byte-order mark (clause 5.2: the file is UTF-8; a BOM is accepted and dropped).
    if (end_ - p_ >= 3 && static_cast<unsigned char>(p_[0]) == 0xEF && static_cast<unsigned char>(p_[1]) == 0xBB &&
        static_cast<unsigned char>(p_[2]) == 0xBF) {
      p_ += 3;
      lines_ = vrml97::LineTracker(p_, end_, file_);
    }
    if (!parseHeader()) return;
    ScopeCtx top;
    top.file_level = true;
    parseStatements(top, scene_.root, /*in_body=*/false, 0);
    if (lc_.opts.keep_comments) scene_.trailing_comment = takeComment();
  }

 private:
  // ---------------------------------------------------------------- low-level scanning

  SourceLoc loc(const char* at) { return lines_.at(at); }
  SourceLoc here() { return loc(p_); }
  bool atEnd() const { return p_ >= end_; }

  void error(const char* at, std::string msg) { sink_.error(loc(at), std::move(msg)); }
  void warning(const char* at, std::string msg) { sink_.warning(loc(at), std::move(msg)); }

  // ---------------------------------------------------------------- lenient reading

  bool lenient() const { return lc_.opts.lenient; }

  // Records what a lenient read skipped (the warning is given by the caller).
  void dropped(DroppedItem::Kind kind, std::string name, std::string extension, SourceLoc at) {
    lc_.owner->dropped.push_back({kind, std::move(name), std::move(extension), at});
  }

  // " (a Cortona extension)" for a known extension, else the spelling suggestion.
  static std::string extensionNote(const std::string& set) { return set.empty() ? "" : " (" + set + ")"; }

  // Skips white space, commas and comments (A.1). Comments are kept for the next statement.
  void skipWs() {
    for (;;) {
      while (p_ < end_ && isWs(*p_)) ++p_;
      if (p_ < end_ && *p_ == '#') {
        const char* start = p_;
        while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
        if (lc_.opts.keep_comments) {
          if (!pending_comment_.empty()) pending_comment_ += '\n';
          pending_comment_.append(start, p_);
        }
        continue;
      }
      if (p_ < end_ && static_cast<unsigned char>(*p_) < 0x20) {
        // Control characters other than TAB/CR/LF are not white space in A.1.
        if (!control_reported_) {
          warning(p_, "control character " + std::to_string(static_cast<int>(*p_)) + " treated as white space");
          control_reported_ = true;
        }
        ++p_;
        continue;
      }
      return;
    }
  }

  // The common case inside number arrays: plain white space; anything else (comments, control
  // characters) goes through skipWs.
  void skipWsFast() {
    while (p_ < end_ && isWs(*p_)) ++p_;
    if (p_ < end_ && (*p_ == '#' || static_cast<unsigned char>(*p_) < 0x20)) skipWs();
  }

  // Comment lines seen since the last call (the writer puts them back before the same item).
  std::string takeComment() {
    std::string c;
    c.swap(pending_comment_);
    return c;
  }

  std::string_view peekId() {
    if (p_ >= end_ || !isIdFirst(*p_)) return {};
    const char* q = p_ + 1;
    while (q < end_ && isIdRest(*q)) ++q;
    return std::string_view(p_, static_cast<std::size_t>(q - p_));
  }

  std::string_view readId() {
    std::string_view id = peekId();
    p_ += id.size();
    return id;
  }

  bool isKeyword(std::string_view id) {
    return id == "DEF" || id == "USE" || id == "PROTO" || id == "EXTERNPROTO" || id == "ROUTE" || id == "TO" ||
           id == "IS" || id == "NULL" || id == "TRUE" || id == "FALSE" || id == "eventIn" || id == "eventOut" ||
           id == "field" || id == "exposedField";
  }

  // A description of what is at p_ for "expected X, found Y" messages.
  std::string describeHere() {
    if (atEnd()) return "end of file";
    char c = *p_;
    if (c == '"') return "a string";
    if (isNumStart(c)) {
      const char* q = p_;
      while (q < end_ && !isDelim(*q) && q - p_ < 24) ++q;
      return "'" + std::string(p_, q) + "'";
    }
    if (isIdFirst(c)) {
      std::string_view id = peekId();
      return "'" + std::string(id.substr(0, 40)) + "'";
    }
    if (static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7f) return std::string("'") + c + "'";
    return "byte " + std::to_string(static_cast<unsigned char>(c));
  }

  bool expectChar(char c, const char* what) {
    skipWs();
    if (p_ < end_ && *p_ == c) {
      ++p_;
      return true;
    }
    error(p_, std::string("expected '") + c + "' " + what + ", found " + describeHere());
    return false;
  }

  // Skips a balanced {...} or [...] block starting at p_ (which is at the opening character),
  // honouring strings and comments. Used to recover after an error.
  void skipBalanced() {
    int depth = 0;
    while (p_ < end_) {
      char c = *p_;
      if (c == '"') {
        skipString();
        continue;
      }
      if (c == '#') {
        while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
        continue;
      }
      ++p_;
      if (c == '{' || c == '[') ++depth;
      else if (c == '}' || c == ']') {
        if (--depth <= 0) return;
      }
    }
  }

  void skipString() {
    ++p_;
    while (p_ < end_ && *p_ != '"') {
      if (*p_ == '\\' && p_ + 1 < end_) ++p_;
      ++p_;
    }
    if (p_ < end_) ++p_;
  }

  // Skips one token of any kind (recovery).
  void skipToken() {
    if (atEnd()) return;
    char c = *p_;
    if (c == '"') return skipString();
    if (c == '{' || c == '[') return skipBalanced();
    if (isIdFirst(c)) {
      readId();
      return;
    }
    if (isDelim(c)) {
      ++p_;
      return;
    }
    while (p_ < end_ && !isDelim(*p_)) ++p_;
  }

  // Skips a field value of unknown type (after an unknown field name): a bracketed list, a node
  // statement, or a run of scalars. Stops before the next field name.
  void skipUnknownValue() {
    skipWs();
    if (atEnd()) return;
    char c = *p_;
    if (c == '[') return skipBalanced();
    if (isIdFirst(c)) {
      std::string_view id = peekId();
      if (id == "TRUE" || id == "FALSE" || id == "NULL") {
        readId();
        return;
      }
      if (id == "USE") {
        readId();
        skipWs();
        readId();
        return;
      }
      if (id == "DEF") {
        readId();
        skipWs();
        readId();
        skipWs();
        id = peekId();
      }
      // A node: Name { ... }
      const char* save = p_;
      readId();
      skipWs();
      if (p_ < end_ && *p_ == '{') return skipBalanced();
      p_ = save;
      return;
    }
    while (p_ < end_) {
      skipWs();
      if (p_ < end_ && (*p_ == '"' || isNumStart(*p_))) skipToken();
      else break;
    }
  }

  // Like skipUnknownValue, but a value made of nodes is parsed (and dropped), so that the DEF
  // names inside it still exist for later USEs and ROUTEs: one typo gives one error.
  void discardUnknownValue(ScopeCtx& ctx, int depth) {
    skipWs();
    if (atEnd()) return;
    FieldDecl any;
    any.name = "(unknown field)";
    any.type = FieldType::MFNode;
    any.accepts = kClassAny;
    auto looksLikeNode = [&]() {
      std::string_view id = peekId();
      return !id.empty() && id != "TRUE" && id != "FALSE" && id != "NULL";
    };
    if (*p_ == '[') {
      const char* save = p_;
      ++p_;
      skipWs();
      bool nodes = looksLikeNode();
      p_ = save;
      if (!nodes) return skipBalanced();
      FieldValue scratch(FieldType::MFNode);
      parseMFNode(any, scratch, ctx, depth, nullptr);
      return;
    }
    if (looksLikeNode()) {
      const char* save = p_;
      std::string_view id = readId();
      skipWs();
      bool node = id == "DEF" || id == "USE" || (p_ < end_ && *p_ == '{');
      p_ = save;
      if (!node) return;
      bool ok = true;
      parseNodeStatement(ctx, depth + 1, &ok, true);
      return;
    }
    skipUnknownValue();
  }

  // ---------------------------------------------------------------- header (clause 4.2.2)

  bool parseHeader() {
    const char* line_end = p_;
    while (line_end < end_ && *line_end != '\n' && *line_end != '\r') ++line_end;
    std::string_view line(p_, static_cast<std::size_t>(line_end - p_));
    auto startsWith = [&](std::string_view s) { return line.substr(0, s.size()) == s; };
    if (!startsWith("#")) {
      scene_.had_header = false;
      warning(p_, "missing header '#VRML V2.0 utf8'; reading the file as VRML97");
      return true;
    }
    if (startsWith("#VRML V1.0")) {
      error(p_, "this is a VRML 1.0 file ('#VRML V1.0' header); only VRML97 (VRML 2.0) is supported");
      return false;
    }
    if (startsWith("#X3D")) {
      error(p_, "this is an X3D file (classic VRML encoding, '" + std::string(line.substr(0, 12)) +
                    "' header), not VRML97");
      return false;
    }
    // "#VRML", white space, "V2.0", white space, "utf8", then white space and any text. Extra
    // spaces between the words are accepted (many real files have them).
    std::size_t i = 0;
    auto skipSpaces = [&]() {
      std::size_t s = i;
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      return i > s;
    };
    auto word = [&](std::string_view w) {
      if (line.substr(i, w.size()) != w) return false;
      i += w.size();
      return true;
    };
    bool ok = word("#VRML") && skipSpaces() && word("V2.0") && skipSpaces() && word("utf8");
    if (ok && i < line.size() && line[i] != ' ' && line[i] != '\t') ok = false;
    if (!ok) {
      error(p_, "invalid VRML97 header '" + std::string(line.substr(0, 60)) + "': expected '#VRML V2.0 utf8'");
      return false;
    }
    skipSpaces();
    scene_.header_rest = std::string(line.substr(i));
    while (!scene_.header_rest.empty() && (scene_.header_rest.back() == ' ' || scene_.header_rest.back() == '\t'))
      scene_.header_rest.pop_back();
    p_ = line_end;
    return true;
  }

  // ---------------------------------------------------------------- statements (A.2)

  // Parses statements until end of file (file level) or an unmatched '}' (PROTO body).
  void parseStatements(ScopeCtx& ctx, Scope& out, bool in_body, int depth) {
    for (;;) {
      if (sink_.tooManyErrors()) {
        p_ = end_;
        return;
      }
      skipWs();
      if (atEnd()) return;
      char c = *p_;
      if (c == '}') {
        if (in_body) return;
        error(p_, "unexpected '}' (no node or PROTO is open)");
        ++p_;
        continue;
      }
      if (!isIdFirst(c)) {
        error(p_, "expected a node, PROTO, EXTERNPROTO or ROUTE statement, found " + describeHere());
        skipToken();
        skipStrayScalars();
        continue;
      }
      Statement st;
      if (parseStatement(ctx, st, depth)) out.statements.push_back(st);
    }
  }

  // After an error at a scalar, skips the rest of a run of scalars so one typo gives one error.
  void skipStrayScalars() {
    for (;;) {
      skipWs();
      if (p_ < end_ && (isNumStart(*p_) || *p_ == '"')) skipToken();
      else return;
    }
  }

  // One statement starting at an Id. Returns false when nothing was produced (an error).
  bool parseStatement(ScopeCtx& ctx, Statement& st, int depth) {
    const char* start = p_;
    std::string_view id = peekId();
    if (id == "PROTO" || id == "EXTERNPROTO") {
      std::string comment = takeComment();
      readId();
      ProtoDecl* proto = id == "PROTO" ? parseProto(ctx, start, depth) : parseExternProto(ctx, start);
      if (!proto) return false;
      proto->comment = std::move(comment);
      st.kind = Statement::Kind::kProto;
      st.proto = proto;
      return true;
    }
    if (id == "ROUTE") {
      std::string comment = takeComment();
      readId();
      Route* r = parseRoute(ctx, start);
      if (!r) return false;
      r->comment = std::move(comment);
      st.kind = Statement::Kind::kRoute;
      st.route = r;
      return true;
    }
    if (id == "IMPORT" || id == "EXPORT" || id == "PROFILE" || id == "COMPONENT" || id == "META" || id == "UNIT") {
      error(start, "'" + std::string(id) + "' is an X3D statement, not part of VRML97");
      while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
      return false;
    }
    bool ok = true;
    Node* n = parseNodeStatement(ctx, depth, &ok, /*allow_use=*/true);
    if (!n) return false;
    if (!ok) return false;
    // Clause 4.4.2: the nodes at the top of a file are children nodes. (A PROTO body's first node
    // may be of any class: it gives the PROTO its type.)
    if (ctx.file_level && !checkClass(n, kClassChild, start, "as a top-level node")) return false;
    st.kind = Statement::Kind::kNode;
    st.node = n;
    return true;
  }

  // ---------------------------------------------------------------- nodes (A.3)

  // nodeStatement: node | DEF name node | USE name. Returns the node, or nullptr (error or an
  // unknown node type that was skipped). *ok is false on errors.
  Node* parseNodeStatement(ScopeCtx& ctx, int depth, bool* ok, bool allow_use) {
    (void)allow_use;
    skipWs();
    const char* start = p_;
    std::string_view id = peekId();
    if (id.empty()) {
      error(p_, "expected a node, found " + describeHere());
      *ok = false;
      skipToken();
      return nullptr;
    }
    if (id == "USE") {
      readId();
      skipWs();
      const char* name_at = p_;
      std::string_view name = readId();
      if (name.empty()) {
        error(p_, "expected a node name after USE, found " + describeHere());
        *ok = false;
        return nullptr;
      }
      auto it = ctx.defs.find(std::string(name));
      for (ScopeCtx* f = ctx.use_fallback; it == ctx.defs.end() && f; f = f->use_fallback) {
        it = f->defs.find(std::string(name));
        if (it == f->defs.end()) it = ctx.defs.end();
      }
      if (it == ctx.defs.end()) {
        if (!ctx.failed_defs.count(std::string(name))) {
          std::string extra;
          if (ctx.proto || ctx.parent) extra = " in this PROTO body or default value (each has its own DEF names)";
          error(name_at, "USE '" + std::string(name) + "' names no node DEF'd before it" + extra);
        }
        *ok = false;
        return nullptr;
      }
      Node* n = it->second;
      // A USE of a node that is still open would make the scene graph cyclic (clause 4.6.2); it
      // is legal only through a Script's SFNode field (a Script may refer to itself).
      if (std::find(open_nodes_.begin(), open_nodes_.end(), n) != open_nodes_.end()) {
        bool through_script = false;
        for (auto i = std::find(open_nodes_.begin(), open_nodes_.end(), n); i != open_nodes_.end(); ++i)
          if ((*i)->isScript()) through_script = true;
        if (!through_script) {
          error(name_at, "USE '" + std::string(name) + "' inside the node it names makes the scene graph a cycle");
          *ok = false;
          return nullptr;
        }
      }
      ++use_count_;
      (void)start;
      return n;
    }
    std::string def_name;
    std::string comment = takeComment();
    if (id == "DEF") {
      readId();
      skipWs();
      const char* name_at = p_;
      std::string_view name = readId();
      if (name.empty() || isKeyword(name)) {
        error(name_at, "expected a node name after DEF, found " + describeHere());
        *ok = false;
        skipUnknownValue();
        return nullptr;
      }
      def_name = std::string(name);
      auto prev = ctx.defs.find(def_name);
      if (prev != ctx.defs.end()) {
        SourceLoc was = prev->second->loc;
        warning(name_at, "'" + def_name + "' is DEF'd again (first at line " + std::to_string(was.line) +
                             "); USE refers to the nearest DEF before it");
      }
      skipWs();
      id = peekId();
      if (id.empty()) {
        error(p_, "expected a node type after 'DEF " + def_name + "', found " + describeHere());
        *ok = false;
        ctx.failed_defs.insert(def_name);
        return nullptr;
      }
    }
    if (isKeyword(id)) {
      error(p_, "expected a node, found the keyword '" + std::string(id) + "'");
      *ok = false;
      readId();
      return nullptr;
    }
    const char* type_at = p_;
    readId();
    Node* n = parseNode(id, type_at, def_name, ctx, depth, ok);
    if (!n && !def_name.empty()) ctx.failed_defs.insert(def_name);
    if (n) n->comment = std::move(comment);
    return n;
  }

  const NodeType* lookupType(std::string_view name, ScopeCtx& ctx) {
    for (ScopeCtx* s = &ctx; s; s = s->parent) {
      auto it = s->protos.find(std::string(name));
      if (it != s->protos.end()) return &it->second->type;
    }
    return builtinNodeType(name);
  }

  std::vector<std::string_view> knownTypeNames(ScopeCtx& ctx) {
    std::vector<std::string_view> names;
    for (const NodeType* t : builtinNodeTypes()) names.push_back(t->name);
    for (ScopeCtx* s = &ctx; s; s = s->parent)
      for (auto& kv : s->protos) names.push_back(kv.first);
    return names;
  }

  // The class a node belongs to, for SFNode/MFNode checks. PROTO: the first body node's class;
  // an EXTERNPROTO that was not resolved: any.
  static std::uint32_t classOf(const NodeType* t, int guard = 0) {
    if (!t->proto) return t->node_class;
    if (guard > 32) return kClassAny;
    const ProtoDecl* p = t->proto;
    if (p->is_extern && !p->resolved) return p->type.node_class ? p->type.node_class : kClassAny;
    const Node* first = p->firstBodyNode();
    if (!first) return kClassAny;
    return classOf(first->type, guard + 1);
  }

  // Reports a node of the wrong class for where it is written. Returns false when the caller
  // must leave the node out (lenient reads: the node is skipped with a warning).
  bool checkClass(const Node* n, std::uint32_t accepts, const char* at, const std::string& where) {
    if (accepts == kClassAny || !n) return true;
    std::uint32_t c = classOf(n->type);
    if (c & accepts) return true;
    std::string msg = typeLabel(n->type) + " node is not allowed " + where + ": expected " + describeNodeClass(accepts);
    if (!lenient()) {
      error(at, msg);
      return true;
    }
    warning(at, msg + "; it is left out");
    dropped(DroppedItem::Kind::kNode, n->type->name, "", loc(at));
    skipped_nodes_.insert(n);
    return false;
  }

  bool countNode(const char* at) {
    if (++lc_.nodes > lc_.opts.max_nodes) {
      if (!lc_.node_limit_reported) {
        error(at, "more than " + std::to_string(lc_.opts.max_nodes) +
                      " nodes (the node count limit); raise it with --max-nodes");
        lc_.node_limit_reported = true;
      }
      p_ = end_;
      return false;
    }
    return true;
  }

  Node* parseNode(std::string_view type_name, const char* type_at, const std::string& def_name, ScopeCtx& ctx,
                  int depth, bool* ok) {
    if (depth >= static_cast<int>(lc_.opts.max_nesting_depth)) {
      error(type_at, "nodes nested more than " + std::to_string(lc_.opts.max_nesting_depth) +
                         " levels deep (the nesting limit; raise it with --max-depth)");
      *ok = false;
      p_ = end_;
      return nullptr;
    }
    const NodeType* type = lookupType(type_name, ctx);
    if (!type) {
      std::string set = extensionSetOfNode(type_name);
      std::string msg = "unknown node type '" + std::string(type_name) + "'" +
                        (set.empty() ? suggestion(type_name, knownTypeNames(ctx)) : extensionNote(set));
      skipWs();
      // Lenient: a node of unknown type is skipped; a word not followed by '{' is no node at all.
      if (lenient() && p_ < end_ && *p_ == '{') {
        warning(type_at, msg + ": skipped with its body");
        dropped(DroppedItem::Kind::kNode, std::string(type_name), set, loc(type_at));
      } else {
        error(type_at, msg);
      }
      *ok = false;
      if (p_ < end_ && *p_ == '{') {
        // Everything inside is skipped too: DEF names made there stay usable (one error per
        // mistake), but a ROUTE to them is dropped in lenient reads.
        ++skipping_;
        const std::size_t made_mark = made_.size();
        skipUnknownNodeBody(ctx, depth, type_name);
        dropProtosOfNodesSince(ctx, made_mark, "node '" + std::string(type_name) + "'");
        --skipping_;
      }
      return nullptr;
    }
    skipWs();
    if (p_ >= end_ || *p_ != '{') {
      error(p_, "expected '{' after node type '" + std::string(type_name) + "', found " + describeHere());
      *ok = false;
      return nullptr;
    }
    ++p_;
    if (!countNode(type_at)) {
      *ok = false;
      return nullptr;
    }
    Node* n = scene_.newNode(type);
    n->loc = loc(type_at);
    n->def_name = def_name;
    if (skipping_ > 0) skipped_nodes_.insert(n);
    if (lenient()) made_.push_back(n);
    // The DEF name is visible inside the node's own body (a ROUTE in the body may name it, a
    // Script may USE itself).
    if (!def_name.empty()) {
      ctx.defs[def_name] = n;
      ctx.failed_defs.erase(def_name);
    }
    open_nodes_.push_back(n);
    bool script = n->isScript();
    for (;;) {
      if (sink_.tooManyErrors()) {
        p_ = end_;
        break;
      }
      skipWs();
      if (atEnd()) {
        error(type_at, "node '" + std::string(type_name) + "' is not closed: missing '}' before the end of the file");
        *ok = false;
        break;
      }
      if (*p_ == '}') {
        ++p_;
        break;
      }
      if (!isIdFirst(*p_)) {
        error(p_, "expected a field name or '}' in " + typeLabel(type) + ", found " + describeHere());
        skipToken();
        skipStrayScalars();
        continue;
      }
      const char* name_at = p_;
      std::string_view id = peekId();
      if (id == "ROUTE" || id == "PROTO" || id == "EXTERNPROTO") {
        Statement st;
        if (parseStatement(ctx, st, depth + 1))
          n->inner.emplace_back(static_cast<std::uint32_t>(n->entries.size()), st);
        continue;
      }
      if (id == "eventIn" || id == "eventOut" || id == "field" || id == "exposedField") {
        readId();
        if (!script) {
          error(name_at, "'" + std::string(id) + "' declarations are only allowed in Script nodes and PROTO interfaces");
          skipInterfaceRest();
          continue;
        }
        parseScriptDecl(n, id, name_at, ctx, depth);
        continue;
      }
      readId();
      const std::size_t before = n->entries.size();
      parseFieldEntry(n, id, name_at, ctx, depth);
      flushDeferred(n, before);
    }
    open_nodes_.pop_back();
    return n;
  }

  // Statements read inside one of n's field lists (lenient reads): a ROUTE goes after that field
  // (the DEF names it joins may be in the list), a PROTO or EXTERNPROTO before it (`before`: the
  // entries the node had then), because the nodes after it in the list were read with its type
  // declared; written after the field, a strict reader would meet them before the declaration.
  void flushDeferred(Node* n, std::size_t before) {
    if (deferred_.empty()) return;
    std::vector<std::pair<Node*, Statement>> rest;
    for (auto& [owner, st] : deferred_) {
      if (owner != n) {
        rest.emplace_back(owner, st);
        continue;
      }
      const bool declares = st.kind == Statement::Kind::kProto;  // PROTO or EXTERNPROTO
      const std::size_t at = declares ? std::min(before, n->entries.size()) : n->entries.size();
      // `inner` stays in order of position: a declaration goes before the statements already
      // placed after the entries it precedes.
      auto pos = n->inner.end();
      if (declares)
        pos = std::find_if(n->inner.begin(), n->inner.end(), [&](const auto& e) { return e.first > at; });
      n->inner.insert(pos, {static_cast<std::uint32_t>(at), st});
    }
    deferred_.swap(rest);
  }

  // A PROTO declared inside something a lenient read skips (a field's value, a node of unknown
  // type) goes with it, and so does its name: a later instance is then an unknown node, skipped
  // with a warning, not a node of a type the written file no longer declares (fuzz_vrml).
  void dropSkippedProto(ScopeCtx& ctx, const ProtoDecl& proto, const std::string& skipped) {
    sink_.warning(proto.loc, "PROTO " + proto.name + " was written inside the skipped " + skipped + "; it is dropped");
    dropped(DroppedItem::Kind::kStatement, "PROTO " + proto.name, "", proto.loc);
    auto it = ctx.protos.find(proto.name);
    if (it != ctx.protos.end() && it->second == &proto) ctx.protos.erase(it);
  }

  // The PROTOs declared inside the nodes made since `mark` (in a value or a node a lenient read
  // skips; each already attached to the node it was written in) go with those nodes, and so do
  // their names (fuzz_vrml: a PROTO written in a node body inside a skipped field).
  void dropProtosOfNodesSince(ScopeCtx& ctx, std::size_t mark, const std::string& skipped) {
    for (std::size_t i = mark; i < made_.size(); ++i)
      for (const auto& entry : made_[i]->inner)
        if (entry.second.kind == Statement::Kind::kProto && entry.second.proto) dropSkippedProto(ctx, *entry.second.proto, skipped);
  }

  // The body of a node of unknown type: its fields are unknown too, but the nodes in their values
  // are parsed, so that each unknown node inside is reported at its own position and DEF names
  // inside stay usable. p_ is at '{'.
  void skipUnknownNodeBody(ScopeCtx& ctx, int depth, std::string_view type_name) {
    const char* open = p_;
    ++p_;
    for (;;) {
      if (sink_.tooManyErrors()) {
        p_ = end_;
        return;
      }
      skipWs();
      if (atEnd()) {
        error(open, "'{' of '" + std::string(type_name) + "' is not closed: missing '}' before the end of the file");
        return;
      }
      if (*p_ == '}') {
        ++p_;
        return;
      }
      if (!isIdFirst(*p_)) {
        skipToken();
        continue;
      }
      std::string_view id = peekId();
      if (id == "ROUTE" || id == "PROTO" || id == "EXTERNPROTO") {
        Statement st;
        if (parseStatement(ctx, st, depth + 1) && st.kind == Statement::Kind::kProto && st.proto) {
          dropSkippedProto(ctx, *st.proto, "node '" + std::string(type_name) + "'");
        }
        continue;
      }
      readId();
      if (id == "eventIn" || id == "eventOut" || id == "field" || id == "exposedField") {
        skipInterfaceRest();
        continue;
      }
      skipWs();
      if (peekId() == "IS") {
        readId();
        skipWs();
        readId();
        continue;
      }
      discardUnknownValue(ctx, depth + 1);
    }
  }

  // After a misplaced declaration keyword: skip "Type name [value]".
  void skipInterfaceRest() {
    skipWs();
    readId();
    skipWs();
    readId();
    skipWs();
    if (peekId() == "IS") {
      readId();
      skipWs();
      readId();
      return;
    }
    skipUnknownValue();
  }

  // `name value` or `name IS protoField` in a node body.
  void parseFieldEntry(Node* n, std::string_view name, const char* name_at, ScopeCtx& ctx, int depth) {
    int idx = n->findField(name);
    skipWs();
    bool is_is = peekId() == "IS";
    if (idx < 0 && is_is) {
      // IS may name an exposedField by its event aliases (set_x, x_changed).
      idx = n->findEventIn(name);
      if (idx < 0) idx = n->findEventOut(name);
    }
    if (idx < 0 && !is_is) {
      // A value given to an event alias (set_x, x_changed) of an exposedField.
      int ev = n->findEventIn(name);
      if (ev < 0) ev = n->findEventOut(name);
      if (ev >= 0) {
        const FieldDecl& d = n->decl(static_cast<std::uint32_t>(ev));
        bool in = n->findEventIn(name) >= 0;
        error(name_at, "'" + std::string(name) + "' is the " + (in ? "eventIn" : "eventOut") + " of exposedField '" +
                           d.name + "' of " + typeLabel(n->type) + ": it cannot be given a value (write '" + d.name +
                           "' instead)");
        FieldValue scratch(d.type);
        parseValue(d, scratch, ctx, depth, n, name_at);
        return;
      }
    }
    if (idx < 0) {
      std::vector<std::string_view> names;
      for (std::uint32_t i = 0; i < n->interfaceSize(); ++i) names.push_back(n->decl(i).name);
      std::string set = n->type->builtin ? extensionSetOfField(n->type->name, name) : "";
      std::string msg = "unknown field '" + std::string(name) + "' in " + typeLabel(n->type) +
                        (set.empty() ? suggestion(name, names) : extensionNote(set));
      if (lenient()) {
        warning(name_at, msg + ": skipped with its value");
        dropped(DroppedItem::Kind::kField, n->type->name + "." + std::string(name), set, loc(name_at));
      } else {
        error(name_at, msg);
      }
      if (is_is) {
        readId();
        skipWs();
        readId();
      } else {
        ++skipping_;
        discardUnknownValue(ctx, depth);
        --skipping_;
      }
      return;
    }
    const FieldDecl& d = n->decl(static_cast<std::uint32_t>(idx));
    if (n->entry(static_cast<std::uint32_t>(idx)))
      warning(name_at, "field '" + d.name + "' of " + typeLabel(n->type) + " is given more than once; the last one counts");
    FieldEntry e;
    e.index = static_cast<std::uint32_t>(idx);
    e.loc = loc(name_at);
    e.comment = takeComment();
    if (is_is) {
      readId();
      if (!parseIsRef(d, ctx, e, name_at)) return;
      n->entries.push_back(std::move(e));
      return;
    }
    if (d.access == Access::kEventIn || d.access == Access::kEventOut) {
      error(name_at, std::string("'") + d.name + "' of " + typeLabel(n->type) + " is an " +
                         std::string(accessName(d.access)) + ": it cannot be given a value (only fields and exposedFields can)");
      FieldValue scratch(d.type);
      parseValue(d, scratch, ctx, depth, n, name_at);
      return;
    }
    e.value = FieldValue(d.type);
    const std::size_t mark = sink_.diagnostics().size();
    const std::size_t made_mark = made_.size(), deferred_mark = deferred_.size();
    if (parseValue(d, e.value, ctx, depth, n, name_at)) {
      n->entries.push_back(std::move(e));
      return;
    }
    // Lenient: a value of the wrong type is skipped with its field (the node keeps its default);
    // a value cut off by the end of the file stays an error.
    if (lenient() && !sink_.tooManyErrors() &&
        sink_.demoteErrorsSince(mark, ": the field is skipped", "before the end of the file") > 0) {
      dropped(DroppedItem::Kind::kValue, n->type->name + "." + d.name, "", loc(name_at));
      // What the skipped value held goes with it: a later ROUTE to a node DEF'd in it is dropped
      // (checkRoute), and a statement written inside its [ ] is not kept after the field.
      for (std::size_t i = made_mark; i < made_.size(); ++i) skipped_nodes_.insert(made_[i]);
      for (std::size_t i = deferred_mark; i < deferred_.size(); ++i) {
        const Statement& st = deferred_[i].second;
        if (st.kind == Statement::Kind::kRoute && st.route) {
          const Route& r = *st.route;
          std::string text = "ROUTE " + r.from_node + "." + r.from_event + " TO " + r.to_node + "." + r.to_event;
          sink_.warning(r.loc, text + " was written inside the skipped field '" + d.name + "'; the ROUTE is dropped");
          dropped(DroppedItem::Kind::kRoute, text, "", r.loc);
        } else if (st.kind == Statement::Kind::kProto && st.proto) {
          dropSkippedProto(ctx, *st.proto, "field '" + d.name + "'");
        }
      }
      if (deferred_.size() > deferred_mark) deferred_.resize(deferred_mark);
      dropProtosOfNodesSince(ctx, made_mark, "field '" + d.name + "'");
    }
    // The value was cut short by a word. If that word is not a field of this node, it was meant
    // as part of the value (a typo): skip it, so one mistake gives one error.
    skipWs();
    std::string_view next = peekId();
    if (!next.empty() && n->findField(next) < 0 && n->findEventIn(next) < 0 && n->findEventOut(next) < 0 &&
        !isKeyword(next) && next != "ROUTE" && next != "PROTO" && next != "EXTERNPROTO") {
      const char* save = p_;
      readId();
      skipWs();
      // ... unless a node body follows: then it was a node, handled by the caller's recovery.
      if (p_ < end_ && *p_ == '{') p_ = save;
      else skipStrayScalars();
    }
  }

  // After "IS": the interface field name; checks it against the enclosing PROTO (clause 4.8.3).
  bool parseIsRef(const FieldDecl& d, ScopeCtx& ctx, FieldEntry& e, const char* name_at) {
    skipWs();
    const char* ref_at = p_;
    std::string_view ref = readId();
    if (ref.empty()) {
      error(p_, "expected a PROTO interface name after IS, found " + describeHere());
      return false;
    }
    ProtoDecl* proto = ctx.proto;
    if (!proto) {
      error(name_at, "'" + d.name + " IS " + std::string(ref) + "' outside a PROTO definition (IS is only allowed in PROTO bodies)");
      return false;
    }
    int pi = proto->type.find(ref);
    if (pi < 0) {
      std::vector<std::string_view> names;
      for (const FieldDecl& f : proto->type.fields) names.push_back(f.name);
      error(ref_at, "PROTO " + proto->name + " has no interface field or event '" + std::string(ref) + "'" +
                        suggestion(ref, names));
      return false;
    }
    const FieldDecl& pd = proto->type.fields[static_cast<std::size_t>(pi)];
    if (pd.type != d.type) {
      error(ref_at, "type mismatch: '" + d.name + "' is " + std::string(fieldTypeName(d.type)) + " but " + proto->name +
                        "." + pd.name + " is " + std::string(fieldTypeName(pd.type)));
      return false;
    }
    if (!isAllowed(d.access, pd.access)) {
      error(ref_at, "'" + d.name + "' (" + std::string(accessName(d.access)) + ") cannot be IS'd to " + proto->name + "." +
                        pd.name + " (" + std::string(accessName(pd.access)) + ")");
      return false;
    }
    e.is_ref = std::string(ref);
    return true;
  }

  // A Script's own interface declaration (clause 6.40): eventIn/eventOut/field, optionally IS.
  void parseScriptDecl(Node* n, std::string_view access_kw, const char* at, ScopeCtx& ctx, int depth) {
    if (access_kw == "exposedField") {
      error(at, "Script nodes cannot declare exposedFields (clause 6.40); use a field with an eventIn and eventOut");
      skipInterfaceRest();
      return;
    }
    FieldDecl d;
    d.access = access_kw == "eventIn" ? Access::kEventIn : access_kw == "eventOut" ? Access::kEventOut : Access::kField;
    d.loc = loc(at);
    if (!parseTypeAndName(d)) {
      skipUnknownValue();
      return;
    }
    if (!checkNewDecl(n->type->fields, n->script_fields, d, at, "Script")) {
      skipWs();
      if (peekId() == "IS") {
        readId();
        skipWs();
        readId();
      } else if (d.access == Access::kField) {
        FieldValue scratch(d.type);
        parseValue(d, scratch, ctx, depth, n, at);
      }
      return;
    }
    FieldEntry e;
    e.declaration = true;
    e.loc = d.loc;
    e.comment = takeComment();
    e.index = static_cast<std::uint32_t>(n->type->fields.size() + n->script_fields.size());
    d.default_value = FieldValue(d.type);
    n->script_fields.push_back(d);
    skipWs();
    if (peekId() == "IS") {
      readId();
      if (parseIsRef(n->script_fields.back(), ctx, e, at)) n->entries.push_back(std::move(e));
      return;
    }
    if (d.access == Access::kField) {
      e.value = FieldValue(d.type);
      if (!parseValue(n->script_fields.back(), e.value, ctx, depth, n, at)) return;
      n->script_fields.back().default_value = e.value;
    }
    n->entries.push_back(std::move(e));
  }

  bool parseTypeAndName(FieldDecl& d) {
    skipWs();
    const char* type_at = p_;
    std::string_view tname = readId();
    auto ft = fieldTypeFromName(tname);
    if (!ft) {
      error(type_at, "expected a field type (SFBool, MFVec3f, ...), found " +
                         (tname.empty() ? describeHere() : "'" + std::string(tname) + "'"));
      return false;
    }
    d.type = *ft;
    skipWs();
    const char* name_at = p_;
    std::string_view name = readId();
    if (name.empty() || isKeyword(name)) {
      error(name_at, "expected a field name after " + std::string(tname) + ", found " + describeHere());
      return false;
    }
    d.name = std::string(name);
    return true;
  }

  // Interface names must be unique, and an exposedField x also claims set_x and x_changed
  // (clause 4.7). Reports and returns false on a conflict.
  bool checkNewDecl(const std::vector<FieldDecl>& a, const std::vector<FieldDecl>& b, const FieldDecl& d, const char* at,
                    const std::string& owner) {
    auto conflict = [&](const FieldDecl& o) -> bool {
      if (o.name == d.name) return true;
      if (o.access == Access::kExposedField && (d.name == "set_" + o.name || d.name == o.name + "_changed")) return true;
      if (d.access == Access::kExposedField && (o.name == "set_" + d.name || o.name == d.name + "_changed")) return true;
      return false;
    };
    for (const auto* list : {&a, &b})
      for (const FieldDecl& o : *list)
        if (conflict(o)) {
          std::string was = o.loc.valid() ? " (declared at line " + std::to_string(o.loc.line) + ")" : "";
          error(at, std::string(accessName(d.access)) + " '" + d.name + "' conflicts with " + std::string(accessName(o.access)) +
                        " '" + o.name + "' of " + owner + was);
          return false;
        }
    return true;
  }

  // ---------------------------------------------------------------- field values (A.4)

  bool numberError(const char* at, const FieldDecl& d, const char* what) {
    error(at, std::string("expected ") + what + " for " + std::string(fieldTypeName(d.type)) + " field '" + d.name +
                  "', found " + describeHere());
    return false;
  }

  // Reads one float at p_ (after white space). Returns false (without consuming) when p_ is not
  // a well-formed number; on a malformed number reports and consumes it.
  enum class NumResult { kOk, kNotNumber, kBad };

  NumResult readFloat(float& v) {
    const char* s = p_;
    if (s >= end_ || !isNumStart(*s)) return NumResult::kNotNumber;
    const char* q = s;
    if (*q == '+') ++q;  // std::from_chars does not take a leading '+'
    if (q < end_ && *q == '.' && (q + 1 >= end_ || !(q[1] >= '0' && q[1] <= '9'))) return NumResult::kNotNumber;
    auto res = std::from_chars(q, end_, v);
    if (res.ec == std::errc::result_out_of_range) {
      double dv = 0;
      auto r2 = std::from_chars(q, end_, dv);
      if (r2.ec == std::errc() && std::isfinite(static_cast<float>(dv))) {
        v = static_cast<float>(dv);  // underflow to a denormal or zero
        res.ptr = r2.ptr;
        res.ec = std::errc();
      } else {
        while (p_ < end_ && !isDelim(*p_)) ++p_;
        error(s, "number '" + std::string(s, p_) + "' is out of range for a 32-bit float");
        return NumResult::kBad;
      }
    }
    if (res.ec != std::errc() || (res.ptr < end_ && !isDelim(*res.ptr)) || !std::isfinite(v) ||
        !((*q >= '0' && *q <= '9') || *q == '.' || *q == '-')) {
      while (p_ < end_ && !isDelim(*p_)) ++p_;
      error(s, "malformed number '" + std::string(s, p_) + "'");
      return NumResult::kBad;
    }
    p_ = res.ptr;
    return NumResult::kOk;
  }

  NumResult readDouble(double& v) {
    const char* s = p_;
    if (s >= end_ || !isNumStart(*s)) return NumResult::kNotNumber;
    const char* q = s;
    if (*q == '+') ++q;
    if (q < end_ && *q == '.' && (q + 1 >= end_ || !(q[1] >= '0' && q[1] <= '9'))) return NumResult::kNotNumber;
    auto res = std::from_chars(q, end_, v);
    if (res.ec == std::errc::result_out_of_range) {
      // Underflow reads as 0 (SFTime has no use for 1e-400); overflow is an error.
      const char* e = q;
      while (e < end_ && !isDelim(*e)) ++e;
      std::string text(q, e);
      bool tiny = text.find("e-") != std::string::npos || text.find("E-") != std::string::npos;
      if (tiny) {
        v = 0;
        p_ = e;
        return NumResult::kOk;
      }
      p_ = e;
      error(s, "number '" + std::string(s, e) + "' is out of range");
      return NumResult::kBad;
    }
    if (res.ec != std::errc() || (res.ptr < end_ && !isDelim(*res.ptr)) || !std::isfinite(v) ||
        !((*q >= '0' && *q <= '9') || *q == '.' || *q == '-')) {
      while (p_ < end_ && !isDelim(*p_)) ++p_;
      error(s, "malformed number '" + std::string(s, p_) + "'");
      return NumResult::kBad;
    }
    p_ = res.ptr;
    return NumResult::kOk;
  }

  // int32: decimal or 0x hexadecimal (A.4). Hex values keep their 32-bit pattern (SFImage pixels
  // such as 0xFF0000FF exceed INT32_MAX).
  NumResult readInt(std::int32_t& v) {
    const char* s = p_;
    if (s >= end_ || !isNumStart(*s) || *s == '.') return NumResult::kNotNumber;
    const char* q = s;
    bool neg = false;
    if (*q == '+' || *q == '-') {
      neg = *q == '-';
      ++q;
    }
    // Fast path: up to 9 decimal digits cannot overflow int32 and need no library call.
    {
      const char* d = q;
      std::int32_t acc = 0;
      while (d < end_ && d - q < 9 && *d >= '0' && *d <= '9') acc = acc * 10 + (*d++ - '0');
      if (d > q && (d >= end_ || isDelim(*d))) {
        v = neg ? -acc : acc;
        p_ = d;
        return NumResult::kOk;
      }
    }
    std::from_chars_result res{};
    if (q + 1 < end_ && q[0] == '0' && (q[1] == 'x' || q[1] == 'X')) {
      std::uint32_t u = 0;
      res = std::from_chars(q + 2, end_, u, 16);
      if (res.ec == std::errc() && res.ptr == q + 2) res.ec = std::errc::invalid_argument;
      v = static_cast<std::int32_t>(neg ? 0u - u : u);
    } else {
      std::int64_t w = 0;
      res = std::from_chars(q, end_, w);
      if (res.ec == std::errc()) {
        if (neg) w = -w;
        if (w < std::numeric_limits<std::int32_t>::min() || w > std::numeric_limits<std::int32_t>::max())
          res.ec = std::errc::result_out_of_range;
        v = static_cast<std::int32_t>(w);
      }
    }
    if (res.ec != std::errc() || (res.ptr < end_ && !isDelim(*res.ptr))) {
      while (p_ < end_ && !isDelim(*p_)) ++p_;
      if (res.ec == std::errc::result_out_of_range)
        error(s, "integer '" + std::string(s, p_) + "' is out of the 32-bit range");
      else
        error(s, "malformed integer '" + std::string(s, p_) + "'");
      return NumResult::kBad;
    }
    p_ = res.ptr;
    return NumResult::kOk;
  }

  // Counts the number tokens up to the closing ']' so an MF array is allocated once. Only an
  // estimate: a comment containing ']' ends the count early (then the vector grows normally).
  std::size_t countTokensToBracket() {
    const char* q = p_;
    const void* close = std::memchr(q, ']', static_cast<std::size_t>(end_ - q));
    const char* stop = close ? static_cast<const char*>(close) : end_;
    return vrml97::countTokenStarts(q, stop);
  }

  bool parseFloatElements(const FieldDecl& d, std::vector<float>& out, int count) {
    for (int i = 0; i < count; ++i) {
      skipWs();
      float v = 0;
      NumResult r = readFloat(v);
      if (r == NumResult::kNotNumber) return numberError(p_, d, count > 1 ? "a number" : "a number");
      if (r == NumResult::kBad) return false;
      out.push_back(v);
    }
    return true;
  }

  // Reads a string (clause 5.9): \" and \\ are escapes; any other backslash is kept as written
  // (Script source such as 'a\n' keeps its meaning for the script engine).
  bool readString(std::string& out) {
    const char* s = p_;
    ++p_;
    for (;;) {
      const char* q = p_;
      while (q < end_ && *q != '"' && *q != '\\') ++q;
      out.append(p_, q);
      p_ = q;
      if (p_ >= end_) {
        error(s, "string is not closed: missing '\"' before the end of the file");
        return false;
      }
      if (*p_ == '"') {
        ++p_;
        return true;
      }
      // backslash
      if (p_ + 1 < end_ && (p_[1] == '"' || p_[1] == '\\')) {
        out += p_[1];
        p_ += 2;
      } else {
        out += '\\';
        ++p_;
      }
    }
  }

  bool parseValue(const FieldDecl& d, FieldValue& v, ScopeCtx& ctx, int depth, Node* owner, const char* name_at) {
    (void)name_at;
    skipWs();
    FieldType t = d.type;
    switch (t) {
      case FieldType::SFBool: {
        const char* at = p_;
        std::string_view id = peekId();
        if (id == "TRUE" || id == "FALSE") {
          readId();
          v.ints().assign(1, id == "TRUE" ? 1 : 0);
          return true;
        }
        error(at, "expected TRUE or FALSE for SFBool field '" + d.name + "', found " + describeHere());
        skipStrayScalars();
        return false;
      }
      case FieldType::SFFloat:
      case FieldType::SFVec2f:
      case FieldType::SFVec3f:
      case FieldType::SFColor:
      case FieldType::SFRotation: {
        v.floats().clear();
        if (!parseFloatElements(d, v.floats(), componentsPerElement(t))) {
          skipStrayScalars();
          return false;
        }
        return true;
      }
      case FieldType::SFTime: {
        double x = 0;
        NumResult r = readDouble(x);
        if (r != NumResult::kOk) {
          if (r == NumResult::kNotNumber) numberError(p_, d, "a number");
          skipStrayScalars();
          return false;
        }
        v.doubles().assign(1, x);
        return true;
      }
      case FieldType::SFInt32: {
        std::int32_t x = 0;
        NumResult r = readInt(x);
        if (r != NumResult::kOk) {
          if (r == NumResult::kNotNumber) numberError(p_, d, "an integer");
          skipStrayScalars();
          return false;
        }
        v.ints().assign(1, x);
        return true;
      }
      case FieldType::SFString: {
        if (p_ >= end_ || *p_ != '"') {
          error(p_, "expected a string for SFString field '" + d.name + "', found " + describeHere());
          skipStrayScalars();
          return false;
        }
        v.strings().assign(1, std::string());
        return readString(v.strings()[0]);
      }
      case FieldType::SFImage: return parseImage(d, v);
      case FieldType::SFNode: {
        const char* at = p_;
        if (peekId() == "NULL") {
          readId();
          v.nodes().assign(1, nullptr);
          return true;
        }
        if (peekId().empty()) {
          error(at, "expected a node or NULL for SFNode field '" + d.name + "', found " + describeHere());
          skipStrayScalars();
          if (p_ < end_ && *p_ == '[') skipBalanced();
          return false;
        }
        bool ok = true;
        Node* n = parseNodeStatement(ctx, depth + 1, &ok, true);
        if (n && !checkClass(n, d.accepts, at, "in field '" + d.name + "'" + ownerLabel(owner))) n = nullptr;
        v.nodes().assign(1, n);
        return n != nullptr;
      }
      case FieldType::MFNode: return parseMFNode(d, v, ctx, depth, owner);
      default: return parseMF(d, v);
    }
  }

  static std::string ownerLabel(const Node* owner) { return owner ? " of " + typeLabel(owner->type) : ""; }

  bool parseImage(const FieldDecl& d, FieldValue& v) {
    auto& ints = v.ints();
    ints.clear();
    const char* at = p_;
    for (int i = 0; i < 3; ++i) {
      skipWs();
      std::int32_t x = 0;
      NumResult r = readInt(x);
      if (r == NumResult::kNotNumber) return numberError(p_, d, "an integer (width, height, components)");
      if (r == NumResult::kBad) return false;
      ints.push_back(x);
    }
    std::int64_t w = ints[0], h = ints[1], c = ints[2];
    if (w < 0 || h < 0 || c < 0 || c > 4) {
      error(at, "SFImage field '" + d.name + "': width and height must be >= 0 and components 0 to 4 (clause 5.5)");
      return false;
    }
    std::int64_t pixels = w * h;
    // Each pixel needs at least two bytes of text ("0 "); more pixels than that cannot follow.
    if (pixels > (end_ - p_) / 2 + 1) {
      error(at, "SFImage field '" + d.name + "' declares " + std::to_string(w) + "x" + std::to_string(h) +
                    " pixels, more than the rest of the file can hold");
      p_ = end_;
      return false;
    }
    ints.reserve(static_cast<std::size_t>(3 + pixels));
    for (std::int64_t i = 0; i < pixels; ++i) {
      skipWs();
      std::int32_t x = 0;
      NumResult r = readInt(x);
      if (r != NumResult::kOk) {
        if (r == NumResult::kNotNumber)
          error(p_, "SFImage field '" + d.name + "' has " + std::to_string(i) + " pixels, expected " +
                        std::to_string(pixels) + " (" + std::to_string(w) + "x" + std::to_string(h) + ")");
        return false;
      }
      ints.push_back(x);
    }
    return true;
  }

  // MF values of scalar types: "[ values ]" or one value without brackets (A.4).
  bool parseMF(const FieldDecl& d, FieldValue& v) {
    FieldType t = d.type;
    bool bracket = p_ < end_ && *p_ == '[';
    Storage st = storageOf(t);
    int comps = componentsPerElement(t);
    if (!bracket) {
      // A single value without brackets.
      switch (st) {
        case Storage::kFloat:
          if (!parseFloatElements(d, v.floats(), comps)) return skipStrayScalars(), false;
          return true;
        case Storage::kDouble: {
          double x;
          NumResult r = readDouble(x);
          if (r != NumResult::kOk) {
            if (r == NumResult::kNotNumber) numberError(p_, d, "'[' or a number");
            return skipStrayScalars(), false;
          }
          v.doubles().push_back(x);
          return true;
        }
        case Storage::kInt: {
          std::int32_t x;
          NumResult r = readInt(x);
          if (r != NumResult::kOk) {
            if (r == NumResult::kNotNumber) numberError(p_, d, "'[' or an integer");
            return skipStrayScalars(), false;
          }
          v.ints().push_back(x);
          return true;
        }
        case Storage::kString: {
          if (p_ >= end_ || *p_ != '"') {
            error(p_, "expected '[' or a string for MFString field '" + d.name + "', found " + describeHere());
            return skipStrayScalars(), false;
          }
          v.strings().emplace_back();
          return readString(v.strings().back());
        }
        case Storage::kNode: break;
      }
      return false;
    }
    const char* open = p_;
    ++p_;
    switch (st) {
      case Storage::kFloat: {
        auto& out = v.floats();
        out.reserve(countTokensToBracket());
        for (;;) {
          skipWsFast();
          if (p_ < end_ && *p_ == ']') {
            ++p_;
            break;
          }
          float x;
          NumResult r = readFloat(x);
          if (r == NumResult::kOk) {
            out.push_back(x);
            continue;
          }
          if (r == NumResult::kBad) continue;  // reported; keep reading the array
          if (atEnd()) {
            error(open, "'[' of field '" + d.name + "' is not closed: missing ']' before the end of the file");
            return false;
          }
          error(p_, "expected a number or ']' in " + std::string(fieldTypeName(t)) + " field '" + d.name + "', found " +
                        describeHere());
          return recoverInArray();
        }
        if (out.size() % static_cast<std::size_t>(comps) != 0) {
          error(open, std::string(fieldTypeName(t)) + " field '" + d.name + "' has " + std::to_string(out.size()) +
                          " numbers, not a multiple of " + std::to_string(comps));
          return false;
        }
        return true;
      }
      case Storage::kDouble: {
        auto& out = v.doubles();
        for (;;) {
          skipWs();
          if (p_ < end_ && *p_ == ']') {
            ++p_;
            return true;
          }
          double x;
          NumResult r = readDouble(x);
          if (r == NumResult::kOk) {
            out.push_back(x);
            continue;
          }
          if (r == NumResult::kBad) continue;
          if (atEnd()) {
            error(open, "'[' of field '" + d.name + "' is not closed: missing ']' before the end of the file");
            return false;
          }
          error(p_, "expected a number or ']' in MFTime field '" + d.name + "', found " + describeHere());
          return recoverInArray();
        }
      }
      case Storage::kInt: {
        auto& out = v.ints();
        out.reserve(countTokensToBracket());
        for (;;) {
          skipWsFast();
          if (p_ < end_ && *p_ == ']') {
            ++p_;
            return true;
          }
          std::int32_t x;
          NumResult r = readInt(x);
          if (r == NumResult::kOk) {
            out.push_back(x);
            continue;
          }
          if (r == NumResult::kBad) continue;
          if (atEnd()) {
            error(open, "'[' of field '" + d.name + "' is not closed: missing ']' before the end of the file");
            return false;
          }
          error(p_, "expected an integer or ']' in MFInt32 field '" + d.name + "', found " + describeHere());
          return recoverInArray();
        }
      }
      case Storage::kString: {
        auto& out = v.strings();
        for (;;) {
          skipWs();
          if (p_ < end_ && *p_ == ']') {
            ++p_;
            return true;
          }
          if (atEnd()) {
            error(open, "'[' of field '" + d.name + "' is not closed: missing ']' before the end of the file");
            return false;
          }
          if (*p_ != '"') {
            error(p_, "expected a string or ']' in MFString field '" + d.name + "', found " + describeHere());
            return recoverInArray();
          }
          out.emplace_back();
          if (!readString(out.back())) return false;
        }
      }
      case Storage::kNode: break;
    }
    return false;
  }

  // Inside a bad array: skip to its ']' unless a '}' or a field name comes first (then the ']'
  // is probably missing and the node goes on).
  bool recoverInArray() {
    while (p_ < end_) {
      skipWs();
      if (atEnd()) break;
      char c = *p_;
      if (c == ']') {
        ++p_;
        break;
      }
      if (c == '}') break;
      skipToken();
    }
    return false;
  }

  bool parseMFNode(const FieldDecl& d, FieldValue& v, ScopeCtx& ctx, int depth, Node* owner) {
    auto& out = v.nodes();
    std::string where = "in field '" + d.name + "'" + ownerLabel(owner);
    if (p_ >= end_ || *p_ != '[') {
      const char* at = p_;
      if (peekId().empty() || peekId() == "NULL") {
        error(p_, "expected '[' or a node for MFNode field '" + d.name + "', found " + describeHere());
        if (peekId() == "NULL") readId();
        skipStrayScalars();
        return false;
      }
      bool ok = true;
      Node* n = parseNodeStatement(ctx, depth + 1, &ok, true);
      if (n && checkClass(n, d.accepts, at, where)) out.push_back(n);
      return ok || n;
    }
    const char* open = p_;
    ++p_;
    bool all_ok = true;
    for (;;) {
      if (sink_.tooManyErrors()) {
        p_ = end_;
        return false;
      }
      skipWs();
      if (atEnd()) {
        error(open, "'[' of field '" + d.name + "' is not closed: missing ']' before the end of the file");
        return false;
      }
      if (*p_ == ']') {
        ++p_;
        break;
      }
      if (*p_ == '}') {
        error(p_, "expected a node or ']' in field '" + d.name + "', found '}'");
        return false;
      }
      const char* at = p_;
      if (std::string_view kw = peekId(); kw == "ROUTE" || kw == "PROTO" || kw == "EXTERNPROTO") {
        // Annex A: ROUTE and PROTO statements go between the fields of a node body, not inside a
        // field's [ ] list. One message says so (instead of one per word of the statement); the
        // statement is read, and a lenient read keeps it as if written next to the field: a ROUTE
        // after it, a PROTO before it (flushDeferred).
        std::string what = std::string(kw) + " statement inside the [ ] of field '" + d.name + "'" + ownerLabel(owner);
        if (lenient())
          warning(at, what + (kw == "ROUTE" ? ": read as if written after the ']'" : ": read as if written before the field"));
        else error(at, what + (kw == "ROUTE" ? ": move it after `]`" : ": move it before `" + d.name + "`"));
        Statement st;
        if (parseStatement(ctx, st, depth + 1) && owner && lenient()) deferred_.emplace_back(owner, st);
        continue;
      }
      if (peekId().empty() || peekId() == "NULL") {
        error(p_, "expected a node or ']' in field '" + d.name + "', found " + describeHere());
        skipToken();
        all_ok = false;
        continue;
      }
      bool ok = true;
      Node* n = parseNodeStatement(ctx, depth + 1, &ok, true);
      if (n) {
        if (checkClass(n, d.accepts, at, where)) out.push_back(n);
      } else {
        all_ok = false;
      }
    }
    (void)all_ok;
    return true;
  }

  // ---------------------------------------------------------------- PROTO (clause 4.8)

  ProtoDecl* parseProto(ScopeCtx& ctx, const char* kw_at, int depth) {
    // A PROTO inside a PROTO body is one more level of parser stack, like a nested node: the
    // same limit applies (else 10,000 nested declarations overflow the stack).
    if (depth >= static_cast<int>(lc_.opts.max_nesting_depth)) {
      error(kw_at, "PROTO declarations nested more than " + std::to_string(lc_.opts.max_nesting_depth) +
                       " levels deep (the nesting limit; raise it with --max-depth)");
      p_ = end_;  // nothing after this point can be read in its scope
      return nullptr;
    }
    skipWs();
    const char* name_at = p_;
    std::string_view name = readId();
    if (name.empty() || isKeyword(name)) {
      error(name_at, "expected a PROTO name, found " + describeHere());
      skipToProtoEnd();
      return nullptr;
    }
    ProtoDecl* proto = scene_.newProto();
    proto->name = std::string(name);
    proto->type.name = proto->name;
    proto->loc = loc(kw_at);
    if (!expectChar('[', ("to open the interface of PROTO " + proto->name).c_str())) {
      skipToProtoEnd();
      return nullptr;
    }
    parseInterface(ctx, proto, /*is_extern=*/false, depth);
    if (!expectChar('{', ("to open the body of PROTO " + proto->name).c_str())) {
      skipToProtoEnd();
      return nullptr;
    }
    ScopeCtx body;
    body.parent = &ctx;
    body.proto = proto;
    parseProtoBody(body, proto, depth);
    if (builtinNodeType(proto->name))
      warning(name_at, "PROTO " + proto->name + " hides the built-in node type of the same name");
    auto prev = ctx.protos.find(proto->name);
    if (prev != ctx.protos.end())
      warning(name_at, "PROTO " + proto->name + " is declared again (first at line " +
                           std::to_string(prev->second->loc.line) + "); the new one is used from here on");
    ctx.protos[proto->name] = proto;
    return proto;
  }

  void skipToProtoEnd() {
    // Recovery: skip the interface and body blocks, whichever are present.
    for (int blocks = 0; blocks < 2; ++blocks) {
      skipWs();
      if (p_ < end_ && (*p_ == '[' || *p_ == '{')) skipBalanced();
      else break;
    }
  }

  void parseProtoBody(ScopeCtx& body, ProtoDecl* proto, int depth) {
    const char* open = p_ - 1;
    // protoBody ::= protoStatements rootNodeStatement statements (A.2)
    Scope& out = proto->body;
    for (;;) {
      if (sink_.tooManyErrors()) {
        p_ = end_;
        return;
      }
      skipWs();
      if (atEnd()) {
        error(open, "body of PROTO " + proto->name + " is not closed: missing '}' before the end of the file");
        return;
      }
      if (*p_ == '}') {
        ++p_;
        break;
      }
      if (!isIdFirst(*p_)) {
        error(p_, "expected a node, PROTO or ROUTE in the body of PROTO " + proto->name + ", found " + describeHere());
        skipToken();
        skipStrayScalars();
        continue;
      }
      const char* at = p_;
      bool first_node = out.rootNodes().empty();
      std::string_view id = peekId();
      if (first_node && id == "USE") {
        error(at, "the first node of a PROTO body cannot be a USE (A.2 rootNodeStatement)");
      }
      Statement st;
      if (parseStatement(body, st, depth + 1)) out.statements.push_back(st);
    }
    if (out.rootNodes().empty()) error(open, "PROTO " + proto->name + " has no node in its body (clause 4.8.1)");
  }

  // interfaceDeclarations of a PROTO or EXTERNPROTO, after '['; consumes the closing ']'.
  void parseInterface(ScopeCtx& ctx, ProtoDecl* proto, bool is_extern, int depth) {
    const char* open = p_ - 1;
    for (;;) {
      skipWs();
      if (atEnd()) {
        error(open, "interface of " + proto->name + " is not closed: missing ']'");
        return;
      }
      if (*p_ == ']') {
        ++p_;
        return;
      }
      const char* at = p_;
      std::string_view kw = readId();
      Access access;
      if (kw == "field") access = Access::kField;
      else if (kw == "exposedField") access = Access::kExposedField;
      else if (kw == "eventIn") access = Access::kEventIn;
      else if (kw == "eventOut") access = Access::kEventOut;
      else {
        error(at, "expected eventIn, eventOut, field, exposedField or ']' in the interface of " + proto->name + ", found " +
                      describeHere());
        if (kw.empty()) skipToken();
        skipStrayScalars();
        if (p_ < end_ && *p_ == '{') return;  // the body: the ']' is missing
        continue;
      }
      FieldDecl d;
      d.access = access;
      d.loc = loc(at);
      if (!parseTypeAndName(d)) {
        skipUnknownValue();
        continue;
      }
      d.default_value = FieldValue(d.type);
      bool has_value = !is_extern && (access == Access::kField || access == Access::kExposedField);
      d.has_default = has_value;
      bool fresh = checkNewDecl(proto->type.fields, {}, d, at, (is_extern ? "EXTERNPROTO " : "PROTO ") + proto->name);
      if (has_value) {
        // Each default value has its own DEF namespace (clause 4.8.2); outer PROTOs are visible.
        ScopeCtx value_scope;
        value_scope.parent = &ctx;
        value_scope.use_fallback = &ctx;
        skipWs();
        if (p_ < end_ && *p_ != ']' && peekId() != "field" && peekId() != "exposedField" && peekId() != "eventIn" &&
            peekId() != "eventOut") {
          parseValue(d, d.default_value, value_scope, depth, nullptr, at);
        } else {
          error(p_, "field '" + d.name + "' of PROTO " + proto->name + " needs a default value");
        }
      } else {
        skipWs();
        // An event (or an EXTERNPROTO field) takes no value; report one if written.
        if (p_ < end_ && (isNumStart(*p_) || *p_ == '"' || *p_ == '[' || peekId() == "TRUE" || peekId() == "FALSE" ||
                          peekId() == "NULL")) {
          error(p_, std::string(accessName(access)) + " '" + d.name + "' of " + proto->name + " cannot have a value" +
                        (is_extern ? " in an EXTERNPROTO declaration" : ""));
          skipUnknownValue();
        }
      }
      if (fresh) proto->type.fields.push_back(std::move(d));
    }
  }

  // ---------------------------------------------------------------- EXTERNPROTO (clause 4.9)

  ProtoDecl* parseExternProto(ScopeCtx& ctx, const char* kw_at) {
    skipWs();
    const char* name_at = p_;
    std::string_view name = readId();
    if (name.empty() || isKeyword(name)) {
      error(name_at, "expected an EXTERNPROTO name, found " + describeHere());
      skipToProtoEnd();
      return nullptr;
    }
    ProtoDecl* proto = scene_.newProto();
    proto->is_extern = true;
    proto->name = std::string(name);
    proto->type.name = proto->name;
    proto->loc = loc(kw_at);
    if (!expectChar('[', ("to open the interface of EXTERNPROTO " + proto->name).c_str())) {
      skipToProtoEnd();
      return nullptr;
    }
    parseInterface(ctx, proto, /*is_extern=*/true, 0);
    skipWs();
    const char* urls_at = p_;
    FieldDecl url_decl;
    url_decl.name = "url";
    url_decl.type = FieldType::MFString;
    FieldValue urls(FieldType::MFString);
    if (!parseMF(url_decl, urls)) {
      error(urls_at, "EXTERNPROTO " + proto->name + " needs a url list");
    }
    proto->urls = urls.strings();
    if (lc_.opts.resolve_externprotos) resolveExternProto(proto, urls_at);
    auto prev = ctx.protos.find(proto->name);
    if (prev != ctx.protos.end())
      warning(name_at, "EXTERNPROTO " + proto->name + " is declared again (first at line " +
                           std::to_string(prev->second->loc.line) + "); the new one is used from here on");
    ctx.protos[proto->name] = proto;
    return proto;
  }

  std::string baseDir() const { return directoryOf(file_name_); }

  // Reads and parses (once) a located file, or returns nullptr after reporting why. `what` names
  // the reference in messages ("EXTERNPROTO P url 'x.wrl'"). Inlines inside are loaded when asked.
  Scene* loadExternal(const ResourceRef& ref, SourceLoc at, const std::string& what, bool inlines) {
    if (std::find(lc_.open_files.begin(), lc_.open_files.end(), ref.key) != lc_.open_files.end()) {
      sink_.error(at, what + ": '" + ref.name + "' is already being read: the files refer to each other in a cycle");
      return nullptr;
    }
    auto it = lc_.loaded.find(ref.key);
    if (it != lc_.loaded.end()) return it->second;
    if (lc_.open_files.size() >= lc_.opts.max_file_depth) {
      sink_.error(at, what + ": files nested more than " + std::to_string(lc_.opts.max_file_depth) +
                          " deep (the file depth limit)");
      return nullptr;
    }
    Result<std::string> data = lc_.resolver->read(ref);
    if (!data.ok()) {
      if (isRefusal(data.code())) sink_.error(at, what + ": '" + ref.name + "' " + data.error());
      else sink_.warning(at, what + ": '" + ref.name + "' cannot be read: " + data.error());
      return nullptr;
    }
    if (std::string other = otherFormat(*data); !other.empty()) {
      sink_.warning(at, what + ": '" + ref.name + "' is " + other + ", not VRML97; it is not read");
      return nullptr;
    }
    auto sub = std::make_unique<Scene>();
    Scene* raw = sub.get();
    lc_.owner->externals.push_back(std::move(sub));
    lc_.open_files.push_back(ref.key);
    {
      Parser nested(*data, ref.name, lc_, *raw, sink_);
      nested.parseFile();
      if (inlines) nested.loadInlines();
    }
    lc_.open_files.pop_back();
    lc_.loaded[ref.key] = raw;
    return raw;
  }

  // Locates one url of a reference. Returns the ref; or nullopt with *stop set after an error
  // (a refusal: the url list is not tried further), or with *stop clear when the url names nothing
  // (the next url is tried, clause 4.5.2).
  std::optional<ResourceRef> locateUrl(const std::string& url, ResourceKind kind, SourceLoc at, const std::string& what,
                                       bool* stop) {
    *stop = false;
    ResourceRequest req;
    req.url = url;
    req.base_dir = baseDir();
    req.kind = kind;
    req.inflate_gzip = true;
    req.max_bytes = lc_.opts.max_input_bytes;
    Result<ResourceRef> ref = lc_.resolver->locate(req);
    if (ref.ok()) return std::move(*ref);
    if (isRefusal(ref.code())) {
      sink_.error(at, what + " " + ref.error());
      *stop = true;
    } else if (ref.code() == ErrorCode::kIoError) {
      sink_.warning(at, what + " cannot be read: " + ref.error());
    }
    return std::nullopt;
  }

  void resolveExternProto(ProtoDecl* proto, const char* urls_at) {
    bool remote_seen = false;
    for (const std::string& u : proto->urls) {
      ParsedUrl parsed = parseUrl(u);
      if (std::string builtin = builtinUrnName(parsed); !builtin.empty()) {
        if (const NodeType* bt = builtinNodeType(builtin)) {
          proto->resolved_url = u;
          proto->type.node_class = bt->node_class;
          // The declared interface must be a part of the built-in node's.
          for (const FieldDecl& d : proto->type.fields) {
            int i = bt->find(d.name);
            if (i < 0 || bt->fields[i].type != d.type)
              error(urls_at, "EXTERNPROTO " + proto->name + " declares '" + d.name + "', which built-in " + bt->name +
                                 " does not have with type " + std::string(fieldTypeName(d.type)));
          }
          return;
        }
        continue;
      }
      if (parsed.kind == ParsedUrl::Kind::kRemote) {
        remote_seen = true;
        continue;
      }
      if (parsed.kind != ParsedUrl::Kind::kPath || !lc_.resolver) continue;
      const std::string what = "url '" + u + "' of EXTERNPROTO " + proto->name;
      bool stop = false;
      std::optional<ResourceRef> ref = locateUrl(u, ResourceKind::kExternProto, loc(urls_at), what, &stop);
      if (stop) return;
      if (!ref) continue;
      Scene* ext = loadExternal(*ref, loc(urls_at), what, /*inlines=*/false);
      if (!ext) continue;
      const ProtoDecl* found = findProto(*ext, ref->fragment);
      if (!found) {
        warning(urls_at, "EXTERNPROTO " + proto->name + ": '" + ref->name + "' has no PROTO" +
                             (ref->fragment.empty() ? "" : " named '" + ref->fragment + "'"));
        continue;
      }
      proto->resolved = found;
      proto->resolved_url = u;
      checkExternInterface(proto, found, urls_at);
      return;
    }
    std::string list;
    for (const std::string& u : proto->urls) list += (list.empty() ? "" : ", ") + ("\"" + u + "\"");
    warning(urls_at, "EXTERNPROTO " + proto->name + " is not resolved (" + (list.empty() ? "no url" : list) + ")" +
                         (remote_seen ? "; remote urls are never fetched" : "") +
                         "; its instances are checked against the declared interface only");
  }

  static const ProtoDecl* findProto(const Scene& s, const std::string& name) {
    for (const Statement& st : s.root.statements)
      if (st.kind == Statement::Kind::kProto && (name.empty() || st.proto->name == name)) return st.proto;
    return nullptr;
  }

  void checkExternInterface(ProtoDecl* proto, const ProtoDecl* impl, const char* at) {
    for (FieldDecl& d : proto->type.fields) {
      int i = impl->type.find(d.name);
      if (i < 0) {
        error(at, "EXTERNPROTO " + proto->name + " declares '" + d.name + "', which PROTO " + impl->name + " in '" +
                      fileName(impl->loc.file) + "' does not have");
        continue;
      }
      const FieldDecl& x = impl->type.fields[static_cast<std::size_t>(i)];
      if (x.type != d.type || x.access != d.access) {
        error(at, "EXTERNPROTO " + proto->name + " declares " + std::string(accessName(d.access)) + " " +
                      std::string(fieldTypeName(d.type)) + " '" + d.name + "', but PROTO " + impl->name + " has " +
                      std::string(accessName(x.access)) + " " + std::string(fieldTypeName(x.type)));
        continue;
      }
      // The implementation's default applies to instances (the declaration has none).
      d.default_value = x.default_value;
    }
  }

  // ---------------------------------------------------------------- ROUTE (clause 4.10)

  Route* parseRoute(ScopeCtx& ctx, const char* kw_at) {
    Route r;
    r.loc = loc(kw_at);
    auto part = [&](std::string& node, std::string& event, SourceLoc& where) -> bool {
      skipWs();
      where = here();
      const char* at = p_;
      std::string_view n = readId();
      if (n.empty()) {
        error(at, "expected a node name in ROUTE, found " + describeHere());
        return false;
      }
      skipWs();
      if (p_ >= end_ || *p_ != '.') {
        error(p_, "expected '.' after '" + std::string(n) + "' in ROUTE, found " + describeHere());
        return false;
      }
      ++p_;
      skipWs();
      std::string_view e = readId();
      if (e.empty()) {
        error(p_, "expected an event name after '" + std::string(n) + ".' in ROUTE, found " + describeHere());
        return false;
      }
      node = std::string(n);
      event = std::string(e);
      return true;
    };
    if (!part(r.from_node, r.from_event, r.from_loc)) return skipRouteRest(), nullptr;
    skipWs();
    if (peekId() != "TO") {
      error(p_, "expected TO in ROUTE, found " + describeHere());
      return skipRouteRest(), nullptr;
    }
    readId();
    if (!part(r.to_node, r.to_event, r.to_loc)) return skipRouteRest(), nullptr;
    Route* out = scene_.newRoute();
    *out = r;
    if (!checkRoute(ctx, out)) return nullptr;
    return out;
  }

  void skipRouteRest() { skipStrayScalars(); }

  static std::string eventSuggestion(const Node* n, const std::string& name, bool out) {
    std::vector<std::string> owned;
    for (std::uint32_t i = 0; i < n->interfaceSize(); ++i) {
      const FieldDecl& d = n->decl(i);
      if (d.access == Access::kExposedField) owned.push_back(out ? d.name + "_changed" : "set_" + d.name);
      if (d.access == (out ? Access::kEventOut : Access::kEventIn) || d.access == Access::kExposedField)
        owned.push_back(d.name);
    }
    // The usual slip: an eventOut/eventIn named without its _changed/set_ part.
    std::string full = out ? name + "_changed" : "set_" + name;
    if ((out ? n->findEventOut(full) : n->findEventIn(full)) >= 0) return " (did you mean '" + full + "'?)";
    std::vector<std::string_view> names(owned.begin(), owned.end());
    return suggestion(name, names);
  }

  // Checks a ROUTE's ends (clause 4.10). Returns false when a lenient read drops the ROUTE: it
  // names a node that was skipped, or an event its node does not have (an extension's event).
  bool checkRoute(ScopeCtx& ctx, Route* r) {
    const std::string text = "ROUTE " + r->from_node + "." + r->from_event + " TO " + r->to_node + "." + r->to_event;
    bool drop = false;
    // A problem that a lenient read answers by dropping the ROUTE; strict reads report `msg`.
    auto fail = [&](SourceLoc at, const std::string& msg) {
      if (lenient()) {
        if (!drop) {
          sink_.warning(at, msg + "; the ROUTE is dropped");
          dropped(DroppedItem::Kind::kRoute, text, "", r->loc);
        }
        drop = true;
      } else {
        sink_.error(at, msg);
      }
    };
    auto findNode = [&](const std::string& name, SourceLoc at) -> Node* {
      auto it = ctx.defs.find(name);
      if (it != ctx.defs.end()) {
        if (lenient() && skipped_nodes_.count(it->second)) {
          fail(at, text + " names '" + name + "', which is inside something skipped");
          return nullptr;
        }
        return it->second;
      }
      if (!ctx.failed_defs.count(name))
        sink_.error(at, "ROUTE names node '" + name + "', which no DEF before it names" +
                            (ctx.proto ? std::string(" in the body of PROTO ") + ctx.proto->name : std::string()));
      else if (lenient())
        fail(at, text + " names '" + name + "', a node that was skipped");
      return nullptr;
    };
    r->from = findNode(r->from_node, r->from_loc);
    r->to = findNode(r->to_node, r->to_loc);
    if (!r->from || !r->to) return !drop;
    int out = r->from->findEventOut(r->from_event);
    SourceLoc fe = r->from_loc, te = r->to_loc;
    if (out < 0) {
      int any = r->from->findField(r->from_event);
      std::string why = any >= 0 ? " ('" + r->from_event + "' is " +
                                       std::string(accessName(r->from->decl(static_cast<std::uint32_t>(any)).access)) +
                                       ", which sends no events)"
                                 : "";
      if (why.empty()) why = eventSuggestion(r->from, r->from_event, true);
      fail(fe, typeLabel(r->from->type) + " '" + r->from_node + "' has no eventOut '" + r->from_event + "'" + why);
      return !drop;
    }
    int in = r->to->findEventIn(r->to_event);
    if (in < 0) {
      int any = r->to->findField(r->to_event);
      std::string why = any >= 0 ? " ('" + r->to_event + "' is " +
                                       std::string(accessName(r->to->decl(static_cast<std::uint32_t>(any)).access)) +
                                       ", which receives no events)"
                                 : "";
      if (why.empty()) why = eventSuggestion(r->to, r->to_event, false);
      fail(te, typeLabel(r->to->type) + " '" + r->to_node + "' has no eventIn '" + r->to_event + "'" + why);
      return !drop;
    }
    FieldType a = r->from->decl(static_cast<std::uint32_t>(out)).type;
    FieldType b = r->to->decl(static_cast<std::uint32_t>(in)).type;
    if (a != b)
      fail(r->loc, "ROUTE connects " + std::string(fieldTypeName(a)) + " eventOut " + r->from_node + "." +
                       r->from_event + " to " + std::string(fieldTypeName(b)) + " eventIn " + r->to_node + "." +
                       r->to_event + " (the types must be the same, clause 4.10.2)");
    return !drop;
  }

 public:
  // ---------------------------------------------------------------- Inline (clause 6.25)

  void loadInlines() {
    std::vector<Node*> inlines;
    forEachNode(scene_.root, false, [&](Node* n) {
      if (n->type->builtin && n->type->name == "Inline") inlines.push_back(n);
    });
    for (Node* n : inlines) {
      const FieldEntry* e = n->entry(static_cast<std::uint32_t>(n->findField("url")));
      SourceLoc at = e ? e->loc : n->loc;
      const auto& urls = n->value("url").strings();
      bool loaded = false, remote = false;
      for (const std::string& u : urls) {
        ParsedUrl parsed = parseUrl(u);
        if (parsed.kind == ParsedUrl::Kind::kRemote) remote = true;
        if (parsed.kind != ParsedUrl::Kind::kPath || !lc_.resolver) continue;
        const std::string what = "Inline url '" + u + "'";
        bool stop = false;
        std::optional<ResourceRef> ref = locateUrl(u, ResourceKind::kInline, at, what, &stop);
        if (stop) {
          loaded = true;  // reported
          break;
        }
        if (!ref) continue;
        if (std::find(lc_.open_files.begin(), lc_.open_files.end(), ref->key) != lc_.open_files.end()) {
          sink_.error(at, "Inline '" + u + "' includes a file that is already being read: the Inlines form a cycle");
          loaded = true;
          break;
        }
        Scene* s = loadExternal(*ref, at, what, /*inlines=*/true);
        if (s) {
          scene_.inlined.emplace_back(n, s);
          loaded = true;
          break;
        }
      }
      if (!loaded && !urls.empty())
        sink_.warning(at, std::string("Inline url not loaded") +
                              (remote ? " (remote urls are never fetched)"
                                      : lc_.resolver ? " (no local file found)" : " (no resolver: files are not read)"));
    }
  }

 private:
  const char* begin_;
  const char* p_;
  const char* end_;
  std::string file_name_;
  FileId file_;
  LoadContext& lc_;
  Scene& scene_;
  DiagnosticSink& sink_;
  vrml97::LineTracker lines_;
  std::string pending_comment_;
  std::vector<Node*> open_nodes_;
  int skipping_ = 0;                              // > 0 inside something a lenient read skips
  std::unordered_set<const Node*> skipped_nodes_; // nodes made there (a ROUTE to them is dropped)
  std::vector<std::pair<Node*, Statement>> deferred_;  // statements read inside a field's [ ] (lenient)
  std::vector<const Node*> made_;                  // every node made, in order (lenient reads)
  std::size_t use_count_ = 0;
  bool control_reported_ = false;
};

}  // namespace

std::unique_ptr<Scene> parseVrml(std::string_view text, const std::string& file_name, const ParseOptions& options,
                                 DiagnosticSink& sink) {
  auto scene = std::make_unique<Scene>();
  LoadContext lc;
  lc.opts = options;
  lc.owner = scene.get();
  lc.resolver = options.resolver.get();
  lc.open_files.push_back(lc.resolver ? lc.resolver->keyOf(file_name) : file_name);
  if (text.size() > options.max_input_bytes) {
    sink.error(SourceLoc{internFileName(file_name), 0, 0},
               "input is larger than " + std::to_string(options.max_input_bytes) + " bytes (the input size cap)");
    return scene;
  }
  if (text.size() > std::numeric_limits<std::uint32_t>::max()) {
    sink.error(SourceLoc{internFileName(file_name), 0, 0}, "input is larger than 4 GiB");
    return scene;
  }
  if (options.read_vrml1 && isVrml1(text)) {
    Vrml1Options o1;
    o1.max_nesting_depth = options.max_nesting_depth;
    o1.max_nodes = options.max_nodes;
    return parseVrml1(text, file_name, o1, sink);
  }
  Parser parser(text, file_name, lc, *scene, sink);
  parser.parseFile();
  if (options.load_inlines) parser.loadInlines();
  return scene;
}

std::unique_ptr<Scene> parseVrmlFile(const std::string& path, const ParseOptions& options, DiagnosticSink& sink) {
  ParseOptions opts = options;
  if (!opts.resolver) opts.resolver = defaultFileResolver();
  ResourceRequest req;
  req.url = path;
  req.kind = ResourceKind::kScene;
  req.named_by_user = true;
  req.max_bytes = opts.max_input_bytes;
  Result<Resource> raw = opts.resolver->fetch(req);
  if (!raw.ok()) {
    // The resolver's wording reads after a subject ("... is a directory, not a regular file").
    sink.error(SourceLoc{internFileName(path), 0, 0}, "cannot read file: it " + raw.error());
    auto s = std::make_unique<Scene>();
    s->file = internFileName(path);
    return s;
  }
  if (isGzip(raw->bytes)) {
    Result<std::string> inflated = gunzip(raw->bytes, std::min(opts.max_input_bytes, raw->ref.max_bytes));
    if (!inflated.ok()) {
      sink.error(SourceLoc{internFileName(path), 0, 0}, inflated.error());
      auto s = std::make_unique<Scene>();
      s->file = internFileName(path);
      return s;
    }
    std::string().swap(raw->bytes);  // free the compressed bytes before parsing
    return parseVrml(*inflated, path, opts, sink);
  }
  return parseVrml(raw->bytes, path, opts, sink);
}

}  // namespace iface
