// VRML 1.0 reader: the grammar and the 36 nodes of the VRML 1.0C specification (Bell, Parisi,
// Pesce, 1996), mapped to VRML97 (ISO/IEC 14772-1) the way the VRML 1.0 to 2.0 converters did:
//  - the file is read into a tree of 1.0 nodes (fields typed by the node table below; unknown
//    node types describe their fields with `fields [ ... ]` and may name a known type with isA);
//  - the tree is then traversed with the 1.0 state (spec "Traversal"): property nodes set the
//    current material, coordinates, texture, ... for the shapes after them; Separator saves and
//    restores the whole state, TransformSeparator only the transformation; Group, Switch leak it;
//  - transformations accumulate: each one opens a VRML97 Transform that holds the nodes after it,
//    up to the end of the enclosing Separator, so the products are the same;
//  - each shape becomes a Shape whose Appearance and geometry come from the current state.
#include "parsers/vrml1/vrml1.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

#include "parsers/vrml97/lexer.h"

namespace iface {

namespace {

using vrml97::isIdFirst;
using vrml97::isIdRest;

// VRML 1.0 field types (spec "Fields").
enum class T1 : std::uint8_t {
  SFBitMask, SFBool, SFColor, SFEnum, SFFloat, SFImage, SFLong, SFMatrix, SFRotation, SFString, SFVec2f, SFVec3f,
  MFColor, MFFloat, MFLong, MFString, MFVec2f, MFVec3f,
};

struct TypeName {
  const char* name;
  T1 type;
};
constexpr TypeName kTypeNames[] = {
    {"SFBitMask", T1::SFBitMask}, {"SFBool", T1::SFBool},     {"SFColor", T1::SFColor},   {"SFEnum", T1::SFEnum},
    {"SFFloat", T1::SFFloat},     {"SFImage", T1::SFImage},   {"SFLong", T1::SFLong},     {"SFMatrix", T1::SFMatrix},
    {"SFRotation", T1::SFRotation}, {"SFString", T1::SFString}, {"SFVec2f", T1::SFVec2f}, {"SFVec3f", T1::SFVec3f},
    {"MFColor", T1::MFColor},     {"MFFloat", T1::MFFloat},   {"MFLong", T1::MFLong},     {"MFString", T1::MFString},
    {"MFVec2f", T1::MFVec2f},     {"MFVec3f", T1::MFVec3f},
};

// Numbers per element (0: words or strings).
int numbersPer(T1 t) {
  switch (t) {
    case T1::SFBool: case T1::SFFloat: case T1::SFLong: case T1::MFFloat: case T1::MFLong: return 1;
    case T1::SFVec2f: case T1::MFVec2f: return 2;
    case T1::SFColor: case T1::SFVec3f: case T1::MFColor: case T1::MFVec3f: return 3;
    case T1::SFRotation: return 4;
    case T1::SFMatrix: return 16;
    default: return 0;
  }
}
bool isMulti(T1 t) { return t >= T1::MFColor; }

struct FieldSpec {
  const char* name;
  T1 type;
};
struct NodeSpec {
  const char* name;
  std::vector<FieldSpec> fields;
  bool group = false;  // has children
};

// The 36 node types of VRML 1.0C and their fields (spec "Nodes Reference").
const std::vector<NodeSpec>& nodeSpecs() {
  static const std::vector<NodeSpec> specs = {
      {"AsciiText", {{"string", T1::MFString}, {"spacing", T1::SFFloat}, {"justification", T1::SFEnum}, {"width", T1::MFFloat}}},
      {"Cone", {{"parts", T1::SFBitMask}, {"bottomRadius", T1::SFFloat}, {"height", T1::SFFloat}}},
      {"Coordinate3", {{"point", T1::MFVec3f}}},
      {"Cube", {{"width", T1::SFFloat}, {"height", T1::SFFloat}, {"depth", T1::SFFloat}}},
      {"Cylinder", {{"parts", T1::SFBitMask}, {"radius", T1::SFFloat}, {"height", T1::SFFloat}}},
      {"DirectionalLight", {{"on", T1::SFBool}, {"intensity", T1::SFFloat}, {"color", T1::SFColor}, {"direction", T1::SFVec3f}}},
      {"FontStyle", {{"size", T1::SFFloat}, {"family", T1::SFEnum}, {"style", T1::SFBitMask}}},
      {"Group", {}, true},
      {"IndexedFaceSet", {{"coordIndex", T1::MFLong}, {"materialIndex", T1::MFLong}, {"normalIndex", T1::MFLong},
                          {"textureCoordIndex", T1::MFLong}}},
      {"IndexedLineSet", {{"coordIndex", T1::MFLong}, {"materialIndex", T1::MFLong}, {"normalIndex", T1::MFLong},
                          {"textureCoordIndex", T1::MFLong}}},
      {"Info", {{"string", T1::SFString}}},
      {"LOD", {{"range", T1::MFFloat}, {"center", T1::SFVec3f}}, true},
      {"Material", {{"ambientColor", T1::MFColor}, {"diffuseColor", T1::MFColor}, {"specularColor", T1::MFColor},
                    {"emissiveColor", T1::MFColor}, {"shininess", T1::MFFloat}, {"transparency", T1::MFFloat}}},
      {"MaterialBinding", {{"value", T1::SFEnum}}},
      {"MatrixTransform", {{"matrix", T1::SFMatrix}}},
      {"Normal", {{"vector", T1::MFVec3f}}},
      {"NormalBinding", {{"value", T1::SFEnum}}},
      {"OrthographicCamera", {{"position", T1::SFVec3f}, {"orientation", T1::SFRotation}, {"focalDistance", T1::SFFloat},
                              {"height", T1::SFFloat}}},
      {"PerspectiveCamera", {{"position", T1::SFVec3f}, {"orientation", T1::SFRotation}, {"focalDistance", T1::SFFloat},
                             {"heightAngle", T1::SFFloat}}},
      {"PointLight", {{"on", T1::SFBool}, {"intensity", T1::SFFloat}, {"color", T1::SFColor}, {"location", T1::SFVec3f}}},
      {"PointSet", {{"startIndex", T1::SFLong}, {"numPoints", T1::SFLong}}},
      {"Rotation", {{"rotation", T1::SFRotation}}},
      {"Scale", {{"scaleFactor", T1::SFVec3f}}},
      {"Separator", {{"renderCulling", T1::SFEnum}}, true},
      {"ShapeHints", {{"vertexOrdering", T1::SFEnum}, {"shapeType", T1::SFEnum}, {"faceType", T1::SFEnum},
                      {"creaseAngle", T1::SFFloat}}},
      {"Sphere", {{"radius", T1::SFFloat}}},
      {"SpotLight", {{"on", T1::SFBool}, {"intensity", T1::SFFloat}, {"color", T1::SFColor}, {"location", T1::SFVec3f},
                     {"direction", T1::SFVec3f}, {"dropOffRate", T1::SFFloat}, {"cutOffAngle", T1::SFFloat}}},
      {"Switch", {{"whichChild", T1::SFLong}}, true},
      {"Texture2", {{"filename", T1::SFString}, {"image", T1::SFImage}, {"wrapS", T1::SFEnum}, {"wrapT", T1::SFEnum}}},
      {"Texture2Transform", {{"translation", T1::SFVec2f}, {"rotation", T1::SFFloat}, {"scaleFactor", T1::SFVec2f},
                             {"center", T1::SFVec2f}}},
      {"TextureCoordinate2", {{"point", T1::MFVec2f}}},
      {"Transform", {{"translation", T1::SFVec3f}, {"rotation", T1::SFRotation}, {"scaleFactor", T1::SFVec3f},
                     {"scaleOrientation", T1::SFRotation}, {"center", T1::SFVec3f}}},
      {"TransformSeparator", {}, true},
      {"Translation", {{"translation", T1::SFVec3f}}},
      {"WWWAnchor", {{"name", T1::SFString}, {"description", T1::SFString}, {"map", T1::SFEnum}}, true},
      {"WWWInline", {{"name", T1::SFString}, {"bboxSize", T1::SFVec3f}, {"bboxCenter", T1::SFVec3f}}},
  };
  return specs;
}

const NodeSpec* findSpec(std::string_view name) {
  for (const NodeSpec& s : nodeSpecs())
    if (name == s.name) return &s;
  return nullptr;
}

// A field value as read: numbers (SFImage, SFLong and MFLong as exact integers in doubles) or
// words/strings (SFEnum, SFBitMask words, SFString, MFString).
struct V1Value {
  std::vector<double> num;
  std::vector<std::string> str;
  SourceLoc loc;
};

struct V1Node {
  std::string type;      // as written
  const NodeSpec* spec;  // the node's own spec, or its isA type's; nullptr: unknown, skipped
  std::string def_name;
  SourceLoc loc;
  std::map<std::string, V1Value> fields;
  std::vector<V1Node*> children;
  bool described = false;  // an unknown node read through its `fields [...]` description

  const V1Value* get(const std::string& f) const {
    auto it = fields.find(f);
    return it == fields.end() ? nullptr : &it->second;
  }
  double num(const std::string& f, double fallback, std::size_t i = 0) const {
    const V1Value* v = get(f);
    return v && v->num.size() > i ? v->num[i] : fallback;
  }
  std::vector<double> nums(const std::string& f, std::vector<double> fallback) const {
    const V1Value* v = get(f);
    return v ? v->num : fallback;
  }
  std::string word(const std::string& f, const std::string& fallback) const {
    const V1Value* v = get(f);
    return v && !v->str.empty() ? v->str[0] : fallback;
  }
  bool hasWord(const std::string& f, const std::string& w) const {
    const V1Value* v = get(f);
    return v && std::find(v->str.begin(), v->str.end(), w) != v->str.end();
  }
};

// ------------------------------------------------------------------------------ reading

class Reader {
 public:
  Reader(std::string_view text, const std::string& file_name, const Vrml1Options& o, DiagnosticSink& sink)
      : p_(text.data()), end_(text.data() + text.size()), file_(internFileName(file_name)), o_(o), sink_(sink),
        lines_(text.data(), text.data() + text.size(), file_) {}

  std::vector<V1Node*> readFile() {
    std::vector<V1Node*> roots;
    if (end_ - p_ >= 3 && static_cast<unsigned char>(p_[0]) == 0xEF && static_cast<unsigned char>(p_[1]) == 0xBB &&
        static_cast<unsigned char>(p_[2]) == 0xBF) {
      p_ += 3;
      lines_ = vrml97::LineTracker(p_, end_, file_);
    }
    if (!isVrml1(std::string_view(p_, static_cast<std::size_t>(end_ - p_)))) {
      error(p_, "invalid VRML 1.0 header: expected '#VRML V1.0 ascii'");
      return roots;
    }
    while (p_ < end_ && *p_ != '\n') ++p_;
    for (;;) {
      if (sink_.tooManyErrors()) break;
      skipWs();
      if (p_ >= end_) break;
      V1Node* n = nodeStatement(0);
      if (n) roots.push_back(n);
      else if (p_ < end_ && !failed_) skipToken();
      if (failed_) break;
    }
    return roots;
  }

  std::deque<V1Node>& nodes() { return nodes_; }

 private:
  SourceLoc loc(const char* at) { return lines_.at(at); }
  void error(const char* at, std::string m) { sink_.error(loc(at), std::move(m)); }
  void warning(const char* at, std::string m) { sink_.warning(loc(at), std::move(m)); }

  void skipWs() {
    for (;;) {
      while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\n' || *p_ == ',' ||
                           (static_cast<unsigned char>(*p_) < 0x20)))
        ++p_;
      if (p_ < end_ && *p_ == '#') {
        while (p_ < end_ && *p_ != '\n') ++p_;
        continue;
      }
      return;
    }
  }

  // 1.0 names: any characters but control characters, space, quotes, '+', '.', braces and
  // backslash, not starting with a digit (spec "Instancing"). '(' '|' ')' end a word here, for
  // SFBitMask values.
  static bool wordChar(char c) { return isIdRest(c) && c != '(' && c != ')' && c != '|'; }
  std::string_view peekWord() {
    if (p_ >= end_ || !isIdFirst(*p_) || *p_ == '(' || *p_ == ')' || *p_ == '|') return {};
    const char* q = p_ + 1;
    while (q < end_ && wordChar(*q)) ++q;
    return std::string_view(p_, static_cast<std::size_t>(q - p_));
  }
  std::string_view readWord() {
    std::string_view w = peekWord();
    p_ += w.size();
    return w;
  }

  std::string describeHere() {
    if (p_ >= end_) return "end of file";
    if (std::string_view w = peekWord(); !w.empty()) return "'" + std::string(w.substr(0, 40)) + "'";
    if (static_cast<unsigned char>(*p_) >= 0x20 && static_cast<unsigned char>(*p_) < 0x7f) return std::string("'") + *p_ + "'";
    return "byte " + std::to_string(static_cast<unsigned char>(*p_));
  }

  void skipString() {
    ++p_;
    while (p_ < end_ && *p_ != '"') {
      if (*p_ == '\\' && p_ + 1 < end_) ++p_;
      ++p_;
    }
    if (p_ < end_) ++p_;
  }

  // Skips a balanced block at p_ ('{', '[' or '('), honouring strings and comments. Returns
  // false when the end of the file comes first.
  bool skipBalanced() {
    int depth = 0;
    while (p_ < end_) {
      char c = *p_;
      if (c == '"') {
        skipString();
        continue;
      }
      if (c == '#') {
        while (p_ < end_ && *p_ != '\n') ++p_;
        continue;
      }
      ++p_;
      if (c == '{' || c == '[' || c == '(') ++depth;
      else if (c == '}' || c == ']' || c == ')') {
        if (--depth <= 0) return true;
      }
    }
    return false;
  }

  void skipToken() {
    if (p_ >= end_) return;
    char c = *p_;
    if (c == '"') return skipString();
    if (c == '{' || c == '[' || c == '(') {
      skipBalanced();
      return;
    }
    if (!peekWord().empty()) {
      readWord();
      return;
    }
    ++p_;
    while (p_ < end_ && !vrml97::isDelim(*p_) && *p_ != '(' && *p_ != ')' && *p_ != '|') ++p_;
  }

  // A value of unknown type (an unknown field of a known node): one string, one word, a
  // bracketed or parenthesised block, or a run of numbers.
  void skipUnknownValue() {
    skipWs();
    if (p_ >= end_) return;
    char c = *p_;
    if (c == '"' || c == '[' || c == '(') return skipToken();
    if (!peekWord().empty()) {
      readWord();
      return;
    }
    while (p_ < end_ && (vrml97::isNumStart(*p_) || *p_ == '"')) {
      skipToken();
      skipWs();
    }
  }

  bool readNumber(double& v, bool integer) {
    skipWs();
    const char* s = p_;
    if (s >= end_) return false;
    const char* q = s;
    if (*q == '+') ++q;
    bool neg = false;
    if (integer && q + 2 < end_ + 1 && *q == '-') {
      neg = true;
      ++q;
    }
    if (integer && q + 1 < end_ && q[0] == '0' && (q[1] == 'x' || q[1] == 'X')) {
      std::uint64_t u = 0;
      auto r = std::from_chars(q + 2, end_, u, 16);
      if (r.ec != std::errc() || r.ptr == q + 2) return false;
      v = static_cast<double>(u);
      if (neg) v = -v;
      p_ = r.ptr;
      return true;
    }
    if (integer && neg) --q;
    auto r = std::from_chars(q, end_, v);
    // Values are stored as 32-bit floats (as in VRML97): larger ones are not numbers here.
    if (r.ec != std::errc() || !std::isfinite(v) || std::fabs(v) > std::numeric_limits<float>::max()) return false;
    p_ = r.ptr;
    return true;
  }

  bool readString(std::string& out) {
    skipWs();
    if (p_ < end_ && *p_ == '"') {
      const char* s = p_;
      ++p_;
      while (p_ < end_ && *p_ != '"') {
        if (*p_ == '\\' && p_ + 1 < end_) ++p_;
        out += *p_++;
      }
      if (p_ >= end_) {
        error(s, "string is not closed: missing '\"' before the end of the file");
        return false;
      }
      ++p_;
      return true;
    }
    // An unquoted string: one word (1.0 allows strings without quotes when they have no spaces).
    std::string_view w = readWord();
    if (w.empty()) return false;
    out = std::string(w);
    return true;
  }

  // One element of a value of type t into v. Returns false (after an error) on bad input.
  bool readElement(T1 t, V1Value& v, const std::string& field) {
    int per = numbersPer(t);
    if (per > 0) {
      for (int i = 0; i < per; ++i) {
        double x = 0;
        if (t == T1::SFBool || false) {
          skipWs();
          std::string_view w = peekWord();
          if (w == "TRUE" || w == "FALSE") {
            readWord();
            v.num.push_back(w == "TRUE" ? 1 : 0);
            continue;
          }
        }
        bool integer = t == T1::SFLong || t == T1::MFLong;
        if (!readNumber(x, integer)) {
          error(p_, "expected a number for field '" + field + "', found " + describeHere());
          return false;
        }
        v.num.push_back(x);
      }
      return true;
    }
    switch (t) {
      case T1::SFEnum: {
        skipWs();
        std::string_view w = readWord();
        if (w.empty()) {
          error(p_, "expected a name for SFEnum field '" + field + "', found " + describeHere());
          return false;
        }
        v.str.emplace_back(w);
        return true;
      }
      case T1::SFBitMask: {
        skipWs();
        if (p_ < end_ && *p_ == '(') {
          const char* open = p_++;
          for (;;) {
            skipWs();
            if (p_ >= end_) {
              error(open, "'(' of field '" + field + "' is not closed");
              return false;
            }
            if (*p_ == ')') {
              ++p_;
              return true;
            }
            if (*p_ == '|') {
              ++p_;
              continue;
            }
            std::string_view w = readWord();
            if (w.empty()) {
              error(p_, "expected a name or ')' in SFBitMask field '" + field + "', found " + describeHere());
              return false;
            }
            v.str.emplace_back(w);
          }
        }
        std::string_view w = readWord();
        if (w.empty()) {
          error(p_, "expected a name or '(' for SFBitMask field '" + field + "', found " + describeHere());
          return false;
        }
        v.str.emplace_back(w);
        return true;
      }
      case T1::SFString:
      case T1::MFString: {
        std::string s;
        if (!readString(s)) {
          if (p_ < end_ && *p_ != '"') error(p_, "expected a string for field '" + field + "', found " + describeHere());
          return false;
        }
        v.str.push_back(std::move(s));
        return true;
      }
      case T1::SFImage: {
        double w = 0, h = 0, c = 0;
        if (!readNumber(w, true) || !readNumber(h, true) || !readNumber(c, true) || w < 0 || h < 0 || c < 0 || c > 4) {
          error(p_, "expected width, height and components (0 to 4) for SFImage field '" + field + "'");
          return false;
        }
        double pixels = w * h;
        if (pixels > static_cast<double>(end_ - p_) / 2 + 1) {
          error(p_, "SFImage field '" + field + "' declares more pixels than the rest of the file can hold");
          return false;
        }
        v.num = {w, h, c};
        for (double i = 0; i < pixels; ++i) {
          double x = 0;
          if (!readNumber(x, true)) {
            error(p_, "SFImage field '" + field + "' has too few pixels");
            return false;
          }
          v.num.push_back(x);
        }
        return true;
      }
      default: return false;
    }
  }

  bool readValue(T1 t, V1Value& v, const std::string& field) {
    skipWs();
    v.loc = loc(p_);
    if (!isMulti(t)) return readElement(t, v, field);
    if (p_ < end_ && *p_ == '[') {
      const char* open = p_++;
      for (;;) {
        skipWs();
        if (p_ >= end_) {
          error(open, "'[' of field '" + field + "' is not closed: missing ']' before the end of the file");
          return false;
        }
        if (*p_ == ']') {
          ++p_;
          return true;
        }
        if (!readElement(t, v, field)) {
          // Recover at the list's end.
          while (p_ < end_ && *p_ != ']' && *p_ != '}') skipToken();
          if (p_ < end_ && *p_ == ']') ++p_;
          return false;
        }
      }
    }
    return readElement(t, v, field);
  }

  // `fields [ SFFloat a, MFString isA ]` of a node type the reader does not know (spec
  // "Extensibility"). Returns false (after an error at the fault) when it is malformed.
  bool readFieldDescription(std::vector<std::pair<std::string, T1>>& out) {
    skipWs();
    if (p_ >= end_ || *p_ != '[') {
      error(p_, "expected '[' after 'fields', found " + describeHere());
      return false;
    }
    const char* open = p_++;
    for (;;) {
      skipWs();
      if (p_ >= end_) {
        error(open, "'[' of the fields description is not closed: missing ']' before the end of the file");
        return false;
      }
      if (*p_ == ']') {
        ++p_;
        return true;
      }
      const char* at = p_;
      std::string_view tn = readWord();
      const TypeName* found = nullptr;
      for (const TypeName& t : kTypeNames)
        if (tn == t.name) found = &t;
      if (!found) {
        error(at, "expected a field type (SFFloat, MFString, ...) in the fields description, found " +
                      (tn.empty() ? describeHere() : "'" + std::string(tn) + "'"));
        return false;
      }
      skipWs();
      const char* name_at = p_;
      std::string_view name = readWord();
      if (name.empty()) {
        error(name_at, "expected a field name after " + std::string(tn) + " in the fields description, found " +
                           describeHere());
        return false;
      }
      out.emplace_back(std::string(name), found->type);
    }
  }

  V1Node* nodeStatement(int depth) {
    skipWs();
    const char* start = p_;
    std::string_view w = peekWord();
    if (w.empty()) {
      error(p_, "expected a node, found " + describeHere());
      return nullptr;
    }
    if (w == "USE") {
      readWord();
      skipWs();
      const char* name_at = p_;
      std::string name(readWord());
      auto it = defs_.find(name);
      if (it == defs_.end()) {
        error(name_at, "USE '" + name + "' names no node DEF'd before it");
        return nullptr;
      }
      return it->second;
    }
    std::string def;
    if (w == "DEF") {
      readWord();
      skipWs();
      const char* name_at = p_;
      def = std::string(readWord());
      if (def.empty()) {
        error(name_at, "expected a name after DEF, found " + describeHere());
        return nullptr;
      }
      skipWs();
    }
    const char* type_at = p_;
    std::string type(readWord());
    if (type.empty()) {
      error(p_, "expected a node type, found " + describeHere());
      return nullptr;
    }
    (void)start;
    skipWs();
    if (p_ >= end_ || *p_ != '{') {
      error(p_, "expected '{' after node type '" + type + "', found " + describeHere());
      return nullptr;
    }
    if (depth >= static_cast<int>(o_.max_nesting_depth)) {
      error(type_at, "nodes nested more than " + std::to_string(o_.max_nesting_depth) + " levels deep (the nesting limit)");
      failed_ = true;
      p_ = end_;
      return nullptr;
    }
    if (nodes_.size() >= o_.max_nodes) {
      error(type_at, "more than " + std::to_string(o_.max_nodes) + " nodes (the node count limit)");
      failed_ = true;
      p_ = end_;
      return nullptr;
    }
    const char* open = p_++;
    nodes_.emplace_back();
    V1Node* n = &nodes_.back();
    n->type = type;
    n->def_name = def;
    n->loc = loc(type_at);
    n->spec = findSpec(type);
    std::vector<std::pair<std::string, T1>> described;
    bool skip_node = false;
    if (!n->spec) {
      skipWs();
      if (peekWord() == "fields") {
        const char* fields_at = p_;
        readWord();
        if (!readFieldDescription(described)) {
          // A broken description: the values cannot be typed, so the node is skipped whole.
          p_ = open;
          if (!skipBalanced()) {
            error(open, "'{' of '" + type + "' is not closed: missing '}' before the end of the file");
            failed_ = true;
          }
          (void)fields_at;
          return nullptr;
        }
        n->described = true;
      } else {
        warning(type_at, "unknown VRML 1.0 node type '" + type + "' without a fields description: skipped with its body");
        p_ = open;
        if (!skipBalanced()) {
          error(open, "'{' of '" + type + "' is not closed: missing '}' before the end of the file");
          failed_ = true;
        }
        return nullptr;
      }
    }
    for (;;) {
      if (sink_.tooManyErrors()) {
        p_ = end_;
        failed_ = true;
        break;
      }
      skipWs();
      if (p_ >= end_) {
        error(open, "'{' of '" + type + "' is not closed: missing '}' before the end of the file");
        failed_ = true;
        break;
      }
      if (*p_ == '}') {
        ++p_;
        break;
      }
      const char* at = p_;
      std::string_view id = peekWord();
      if (id.empty()) {
        error(p_, "expected a field name, a node or '}' in " + type + ", found " + describeHere());
        skipToken();
        continue;
      }
      // A child node: DEF, USE or a name followed by '{'.
      const char* save = p_;
      readWord();
      skipWs();
      bool child = id == "DEF" || id == "USE" || (p_ < end_ && *p_ == '{');
      p_ = save;
      if (child) {
        V1Node* c = nodeStatement(depth + 1);
        if (failed_) break;
        if (!c) continue;
        bool is_group = n->spec ? n->spec->group : true;
        if (!is_group) {
          warning(at, type + " has no children: the " + c->type + " node inside it is not read");
          continue;
        }
        n->children.push_back(c);
        continue;
      }
      readWord();
      std::string name(id);
      T1 ft{};
      bool known = false;
      if (n->spec && !n->described)
        for (const FieldSpec& f : n->spec->fields)
          if (name == f.name) {
            ft = f.type;
            known = true;
          }
      if (n->described)
        for (const auto& [fname, t] : described)
          if (fname == name) {
            ft = t;
            known = true;
          }
      if (!known) {
        warning(at, "unknown field '" + name + "' in VRML 1.0 " + type + ": skipped with its value");
        skipUnknownValue();
        continue;
      }
      V1Value v;
      if (readValue(ft, v, name)) n->fields[name] = std::move(v);
      if (p_ >= end_) {
        error(open, "'{' of '" + type + "' is not closed: missing '}' before the end of the file");
        failed_ = true;
        break;
      }
    }
    if (n->described) {
      // isA: the known type this extension node is a kind of (spec "Extensibility").
      const V1Value* isa = n->get("isA");
      const NodeSpec* base = nullptr;
      if (isa)
        for (const std::string& s : isa->str)
          if ((base = findSpec(s))) break;
      if (base) {
        n->spec = base;
        warning(type_at, "VRML 1.0 extension node '" + type + "' is read as its isA type " + base->name +
                             " (its own fields are not mapped)");
      } else {
        warning(type_at, "unknown VRML 1.0 node type '" + type + "' (described by its fields, no known isA type): skipped");
        skip_node = true;
      }
    }
    if (!def.empty()) defs_[def] = n;
    if (skip_node) return nullptr;
    return n;
  }

  const char* p_;
  const char* end_;
  FileId file_;
  const Vrml1Options& o_;
  DiagnosticSink& sink_;
  vrml97::LineTracker lines_;
  std::deque<V1Node> nodes_;
  std::unordered_map<std::string, V1Node*> defs_;
  bool failed_ = false;  // stop: the end of the file or a limit was reached inside a node
};

// ------------------------------------------------------------------------------ mapping to VRML97

// The 1.0 traversal state (spec "Traversal State"): the last property node of each kind.
struct State {
  const V1Node* material = nullptr;
  const V1Node* material_binding = nullptr;
  const V1Node* normal_binding = nullptr;
  const V1Node* normal = nullptr;
  const V1Node* coord = nullptr;
  const V1Node* texcoord = nullptr;
  const V1Node* texture = nullptr;
  const V1Node* texture_transform = nullptr;
  const V1Node* hints = nullptr;
  const V1Node* font = nullptr;
};

class Mapper {
 public:
  Mapper(Scene& out, DiagnosticSink& sink) : out_(out), sink_(sink) {}

  void run(const std::vector<V1Node*>& roots) {
    State st;
    std::size_t cont = root();
    for (const V1Node* r : roots) visit(r, st, cont, 0);
    for (Container& c : conts_)
      if (c.node) c.node->set(c.field, FieldValue::ofNodes(FieldType::MFNode, c.kids));
    for (Node* n : conts_[0].kids) out_.root.statements.push_back({Statement::Kind::kNode, n, nullptr, nullptr});
  }

 private:
  struct Container {
    Node* node = nullptr;  // nullptr: the file's top level
    std::string field = "children";
    std::vector<Node*> kids;
  };

  std::size_t root() {
    if (conts_.empty()) conts_.emplace_back();
    return 0;
  }

  Node* make(const char* type, const V1Node* from) {
    Node* n = out_.newNode(builtinNodeType(type));
    if (from) n->loc = from->loc;
    return n;
  }

  // A DEF name for the first VRML97 node made from a DEF'd 1.0 node; later ones (USE) share the
  // node itself where they can, else stay unnamed.
  void name(Node* n, const V1Node* from) {
    if (from->def_name.empty() || named_.count(from)) return;
    // VRML97 keywords cannot be DEF names (A.3); such a node stays unnamed.
    for (const char* kw : {"DEF", "USE", "PROTO", "EXTERNPROTO", "ROUTE", "TO", "IS", "NULL", "TRUE", "FALSE", "eventIn",
                           "eventOut", "field", "exposedField"})
      if (from->def_name == kw) return;
    std::string base = from->def_name, nm = base;
    for (int i = 2; used_names_.count(nm); ++i) nm = base + "_" + std::to_string(i);
    used_names_.insert(nm);
    named_.insert(from);
    n->def_name = nm;
  }

  void add(std::size_t cont, Node* n) { conts_[cont].kids.push_back(n); }
  std::size_t open(Node* n, const char* field = "children") {
    conts_.emplace_back();
    conts_.back().node = n;
    conts_.back().field = field;
    return conts_.size() - 1;
  }

  void warn(const V1Node* n, const std::string& m) { sink_.warning(n->loc, m); }

  static FieldValue f3(const std::vector<double>& v, FieldType t = FieldType::SFVec3f) {
    std::vector<float> f(v.begin(), v.end());
    return FieldValue::ofFloats(t, f);
  }
  static FieldValue f1(double v) { return FieldValue::ofFloats(FieldType::SFFloat, {static_cast<float>(v)}); }

  void visit(const V1Node* n, State& st, std::size_t& cont, int depth) {
    if (!n || !n->spec || depth > 1024) return;
    if (std::find(stack_.begin(), stack_.end(), n) != stack_.end()) {
      warn(n, "USE of '" + n->def_name + "' inside itself is not followed");
      return;
    }
    stack_.push_back(n);
    visitNode(n, st, cont, depth);
    stack_.pop_back();
  }

  void children(const V1Node* n, State& st, std::size_t& cont, int depth) {
    for (const V1Node* c : n->children) visit(c, st, cont, depth + 1);
  }

  void visitNode(const V1Node* n, State& st, std::size_t& cont, int depth) {
    const std::string t = n->spec->name;
    // Grouping (spec: Separator saves and restores the state; TransformSeparator only the
    // transformation; Group and Switch do neither).
    if (t == "Separator") {
      Node* g = make("Group", n);
      name(g, n);
      add(cont, g);
      State inner = st;
      std::size_t c = open(g);
      children(n, inner, c, depth);
      return;
    }
    if (t == "TransformSeparator") {
      Node* g = make("Group", n);
      name(g, n);
      add(cont, g);
      std::size_t c = open(g);
      children(n, st, c, depth);
      return;
    }
    if (t == "Group") {
      children(n, st, cont, depth);
      return;
    }
    if (t == "Switch") {
      // A VRML97 Switch of the children, each read with the state as it is here (a chosen child's
      // property changes do not reach the nodes after the Switch, as they would in 1.0).
      int which = static_cast<int>(n->num("whichChild", -1));
      if (which == -3) {  // SO_SWITCH_ALL: every child, like a Group
        children(n, st, cont, depth);
        return;
      }
      Node* sw = make("Switch", n);
      name(sw, n);
      sw->set("whichChoice", FieldValue::ofInts(FieldType::SFInt32, {which}));
      add(cont, sw);
      std::vector<Node*> choice;
      for (const V1Node* c : n->children) {
        Node* g = make("Group", c);
        State inner = st;
        std::size_t ci = open(g);
        visit(c, inner, ci, depth + 1);
        choice.push_back(g);
      }
      sw->set("choice", FieldValue::ofNodes(FieldType::MFNode, choice));
      return;
    }
    if (t == "LOD") {
      Node* lod = make("LOD", n);
      name(lod, n);
      add(cont, lod);
      std::vector<double> range = n->nums("range", {});
      lod->set("range", f3(range, FieldType::MFFloat));
      lod->set("center", f3(n->nums("center", {0, 0, 0})));
      std::vector<Node*> level;
      for (const V1Node* c : n->children) {
        Node* g = make("Group", c);
        State inner = st;
        std::size_t ci = open(g);
        visit(c, inner, ci, depth + 1);
        level.push_back(g);
      }
      lod->set("level", FieldValue::ofNodes(FieldType::MFNode, level));
      return;
    }
    if (t == "WWWAnchor") {
      Node* a = make("Anchor", n);
      name(a, n);
      std::string url = n->word("name", "");
      if (!url.empty()) a->set("url", FieldValue::ofStrings(FieldType::MFString, {url}));
      if (n->get("description")) a->set("description", FieldValue::ofStrings(FieldType::SFString, {n->word("description", "")}));
      if (n->word("map", "NONE") == "POINT")
        warn(n, "WWWAnchor map POINT (the picked point added to the url) has no VRML97 equivalent");
      add(cont, a);
      State inner = st;
      std::size_t c = open(a);
      children(n, inner, c, depth);
      return;
    }
    if (t == "WWWInline") {
      Node* in = make("Inline", n);
      name(in, n);
      std::string url = n->word("name", "");
      if (!url.empty()) in->set("url", FieldValue::ofStrings(FieldType::MFString, {url}));
      if (n->get("bboxSize")) in->set("bboxSize", f3(n->nums("bboxSize", {0, 0, 0})));
      if (n->get("bboxCenter")) in->set("bboxCenter", f3(n->nums("bboxCenter", {0, 0, 0})));
      add(cont, in);
      return;
    }
    // Transformations: a Transform holding everything after it in this group.
    if (t == "Translation" || t == "Rotation" || t == "Scale" || t == "Transform" || t == "MatrixTransform") {
      Node* x = make("Transform", n);
      name(x, n);
      if (t == "Translation") x->set("translation", f3(n->nums("translation", {0, 0, 0})));
      if (t == "Rotation") x->set("rotation", f3(n->nums("rotation", {0, 0, 1, 0}), FieldType::SFRotation));
      if (t == "Scale") x->set("scale", f3(n->nums("scaleFactor", {1, 1, 1})));
      if (t == "Transform") {
        x->set("translation", f3(n->nums("translation", {0, 0, 0})));
        x->set("rotation", f3(n->nums("rotation", {0, 0, 1, 0}), FieldType::SFRotation));
        x->set("scale", f3(n->nums("scaleFactor", {1, 1, 1})));
        x->set("scaleOrientation", f3(n->nums("scaleOrientation", {0, 0, 1, 0}), FieldType::SFRotation));
        x->set("center", f3(n->nums("center", {0, 0, 0})));
      }
      if (t == "MatrixTransform") matrixToTransform(n, x);
      add(cont, x);
      cont = open(x);
      return;
    }
    // Properties.
    if (t == "Material") st.material = n;
    else if (t == "MaterialBinding") st.material_binding = n;
    else if (t == "NormalBinding") st.normal_binding = n;
    else if (t == "Normal") st.normal = n;
    else if (t == "Coordinate3") st.coord = n;
    else if (t == "TextureCoordinate2") st.texcoord = n;
    else if (t == "Texture2") st.texture = n;
    else if (t == "Texture2Transform") st.texture_transform = n;
    else if (t == "ShapeHints") st.hints = n;
    else if (t == "FontStyle") st.font = n;
    if (t == "Material" || t == "MaterialBinding" || t == "NormalBinding" || t == "Normal" || t == "Coordinate3" ||
        t == "TextureCoordinate2" || t == "Texture2" || t == "Texture2Transform" || t == "ShapeHints" || t == "FontStyle")
      return;
    if (t == "Info") {
      Node* w = make("WorldInfo", n);
      name(w, n);
      w->set("info", FieldValue::ofStrings(FieldType::MFString, {n->word("string", "")}));
      add(cont, w);
      return;
    }
    if (t == "PerspectiveCamera" || t == "OrthographicCamera") {
      Node* v = make("Viewpoint", n);
      name(v, n);
      v->set("position", f3(n->nums("position", {0, 0, 1})));
      v->set("orientation", f3(n->nums("orientation", {0, 0, 1, 0}), FieldType::SFRotation));
      if (t == "PerspectiveCamera") {
        v->set("fieldOfView", f1(n->num("heightAngle", 0.785398)));
      } else {
        warn(n, "OrthographicCamera: VRML97 has only perspective viewpoints; it becomes a Viewpoint at the same place");
      }
      add(cont, v);
      return;
    }
    if (t == "DirectionalLight" || t == "PointLight" || t == "SpotLight") {
      Node* l = make(t.c_str(), n);
      name(l, n);
      l->set("on", FieldValue::ofBool(n->num("on", 1) != 0));
      l->set("intensity", f1(n->num("intensity", 1)));
      l->set("color", f3(n->nums("color", {1, 1, 1}), FieldType::SFColor));
      if (t != "PointLight") l->set("direction", f3(n->nums("direction", {0, 0, -1})));
      if (t != "DirectionalLight") l->set("location", f3(n->nums("location", {0, 0, 1})));
      if (t == "SpotLight") {
        double cut = n->num("cutOffAngle", 0.785398);
        l->set("cutOffAngle", f1(cut));
        l->set("beamWidth", f1(cut));
        if (n->num("dropOffRate", 0) != 0)
          warn(n, "SpotLight dropOffRate has no VRML97 equivalent; the beam is drawn without its fall-off");
      }
      add(cont, l);
      return;
    }
    if (t == "Cube" || t == "Sphere" || t == "Cone" || t == "Cylinder" || t == "IndexedFaceSet" || t == "IndexedLineSet" ||
        t == "PointSet" || t == "AsciiText") {
      Node* shape = make("Shape", n);
      name(shape, n);
      Node* geometry = makeGeometry(n, st);
      if (!geometry) return;
      shape->set("appearance", FieldValue::ofNodes(FieldType::SFNode, {makeAppearance(n, st, t)}));
      shape->set("geometry", FieldValue::ofNodes(FieldType::SFNode, {geometry}));
      add(cont, shape);
      return;
    }
  }

  // Rows of a 1.0 matrix (row vectors: p' = p M, translation in the last row) into T R S.
  void matrixToTransform(const V1Node* n, Node* x) {
    std::vector<double> m = n->nums("matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
    if (m.size() != 16) return;
    double r[3][3];
    double s[3];
    for (int i = 0; i < 3; ++i) {
      s[i] = std::sqrt(m[i * 4] * m[i * 4] + m[i * 4 + 1] * m[i * 4 + 1] + m[i * 4 + 2] * m[i * 4 + 2]);
      for (int k = 0; k < 3; ++k) r[i][k] = s[i] > 0 ? m[i * 4 + k] / s[i] : (i == k ? 1 : 0);
    }
    double det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
                 r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    if (det < 0) {
      s[0] = -s[0];
      for (int k = 0; k < 3; ++k) r[0][k] = -r[0][k];
    }
    double shear = std::fabs(r[0][0] * r[1][0] + r[0][1] * r[1][1] + r[0][2] * r[1][2]) +
                   std::fabs(r[0][0] * r[2][0] + r[0][1] * r[2][1] + r[0][2] * r[2][2]) +
                   std::fabs(r[1][0] * r[2][0] + r[1][1] * r[2][1] + r[1][2] * r[2][2]);
    if (shear > 1e-4 || std::fabs(m[3]) + std::fabs(m[7]) + std::fabs(m[11]) > 1e-9 || std::fabs(m[15] - 1) > 1e-9)
      warn(n, "MatrixTransform with shear or projection has no VRML97 Transform; it is approximated by its "
              "translation, rotation and axis scales");
    // Column-vector rotation R = transpose(rows): R e_i = row i. Axis-angle from R.
    double R[3][3];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) R[k][i] = r[i][k];
    double tr = R[0][0] + R[1][1] + R[2][2];
    double angle = std::acos(std::clamp((tr - 1) / 2, -1.0, 1.0));
    double ax = R[2][1] - R[1][2], ay = R[0][2] - R[2][0], az = R[1][0] - R[0][1];
    double len = std::sqrt(ax * ax + ay * ay + az * az);
    if (len < 1e-9) {
      if (angle > 3.0) {  // a half turn: the axis from the diagonal
        ax = std::sqrt(std::max(0.0, (R[0][0] + 1) / 2));
        ay = std::sqrt(std::max(0.0, (R[1][1] + 1) / 2));
        az = std::sqrt(std::max(0.0, (R[2][2] + 1) / 2));
        if (R[0][1] < 0) ay = -ay;
        if (R[0][2] < 0) az = -az;
      } else {
        ax = 0, ay = 0, az = 1, angle = 0;
      }
    } else {
      ax /= len, ay /= len, az /= len;
    }
    x->set("translation", f3({m[12], m[13], m[14]}));
    x->set("rotation", f3({ax, ay, az, angle}, FieldType::SFRotation));
    x->set("scale", f3({s[0], s[1], s[2]}));
  }

  // ---- appearance

  std::string binding(const V1Node* b) { return b ? b->word("value", "DEFAULT") : "DEFAULT"; }

  Node* makeMaterial(const V1Node* m) {
    auto it = material_of_.find(m);
    if (it != material_of_.end()) return it->second;
    Node* mat = make("Material", m);
    if (m) name(mat, m);
    auto col = [&](const char* f, std::vector<double> d) {
      std::vector<double> v = m ? m->nums(f, d) : d;
      if (v.size() < 3) v = d;
      v.resize(3);
      return v;
    };
    std::vector<double> diffuse = col("diffuseColor", {0.8, 0.8, 0.8});
    std::vector<double> ambient = col("ambientColor", {0.2, 0.2, 0.2});
    mat->set("diffuseColor", f3(diffuse, FieldType::SFColor));
    mat->set("specularColor", f3(col("specularColor", {0, 0, 0}), FieldType::SFColor));
    mat->set("emissiveColor", f3(col("emissiveColor", {0, 0, 0}), FieldType::SFColor));
    // VRML97's ambient colour is ambientIntensity * diffuseColor (clause 4.14.4): the intensity
    // that gives the 1.0 ambient colour's mean from the diffuse colour's.
    double dm = (diffuse[0] + diffuse[1] + diffuse[2]) / 3, am = (ambient[0] + ambient[1] + ambient[2]) / 3;
    mat->set("ambientIntensity", f1(dm > 1e-6 ? std::clamp(am / dm, 0.0, 1.0) : 0.0));
    mat->set("shininess", f1(m ? m->num("shininess", 0.2) : 0.2));
    mat->set("transparency", f1(m ? m->num("transparency", 0) : 0));
    if (m) {
      for (const char* f : {"ambientColor", "specularColor", "emissiveColor", "shininess", "transparency"}) {
        const V1Value* v = m->get(f);
        std::size_t per = std::string(f) == "shininess" || std::string(f) == "transparency" ? 1 : 3;
        if (v && v->num.size() > per) {
          warn(m, std::string("Material ") + f + " has several values: VRML97 varies only the diffuse colour per face "
                                             "or vertex; the first value is used");
          break;
        }
      }
    }
    material_of_[m] = mat;
    return mat;
  }

  Node* makeAppearance(const V1Node* shape, const State& st, const std::string& kind) {
    Node* app = make("Appearance", shape);
    app->set("material", FieldValue::ofNodes(FieldType::SFNode, {makeMaterial(st.material)}));
    (void)kind;
    if (const V1Node* tx = st.texture) {
      Node* t = nullptr;
      std::string file = tx->word("filename", "");
      const V1Value* img = tx->get("image");
      if (!file.empty()) {
        t = make("ImageTexture", tx);
        t->set("url", FieldValue::ofStrings(FieldType::MFString, {file}));
      } else if (img && img->num.size() >= 3 && img->num[0] > 0 && img->num[1] > 0) {
        t = make("PixelTexture", tx);
        std::vector<std::int32_t> px;
        for (double v : img->num) px.push_back(static_cast<std::int32_t>(static_cast<std::int64_t>(v)));
        t->set("image", FieldValue::ofInts(FieldType::SFImage, px));
      }
      if (t) {
        t->set("repeatS", FieldValue::ofBool(tx->word("wrapS", "REPEAT") != "CLAMP"));
        t->set("repeatT", FieldValue::ofBool(tx->word("wrapT", "REPEAT") != "CLAMP"));
        app->set("texture", FieldValue::ofNodes(FieldType::SFNode, {t}));
        if (const V1Node* tt = st.texture_transform) {
          Node* x = make("TextureTransform", tt);
          x->set("translation", f3(tt->nums("translation", {0, 0}), FieldType::SFVec2f));
          x->set("rotation", f1(tt->num("rotation", 0)));
          x->set("scale", f3(tt->nums("scaleFactor", {1, 1}), FieldType::SFVec2f));
          x->set("center", f3(tt->nums("center", {0, 0}), FieldType::SFVec2f));
          app->set("textureTransform", FieldValue::ofNodes(FieldType::SFNode, {x}));
        }
      }
    }
    return app;
  }

  // ---- geometry

  Node* coordinate(const V1Node* c) {
    auto it = coord_of_.find(c);
    if (it != coord_of_.end()) return it->second;
    Node* n = make("Coordinate", c);
    if (c) name(n, c);
    n->set("point", f3(c ? c->nums("point", {0, 0, 0}) : std::vector<double>{0, 0, 0}, FieldType::MFVec3f));
    coord_of_[c] = n;
    return n;
  }

  static std::vector<std::int32_t> ints(const V1Node* n, const char* f) {
    std::vector<std::int32_t> out;
    if (const V1Value* v = n->get(f))
      for (double d : v->num) out.push_back(static_cast<std::int32_t>(d));
    // The 1.0 default for the index fields is [-1]: no indices.
    if (out.size() == 1 && out[0] == -1) out.clear();
    return out;
  }

  // Colours from the Material's diffuse colours under the current MaterialBinding (spec
  // MaterialBinding: OVERALL, PER_PART, PER_FACE, PER_VERTEX and their _INDEXED forms).
  void bindColors(Node* g, const V1Node* n, const State& st, bool lines) {
    std::string b = binding(st.material_binding);
    const V1Value* dv = st.material ? st.material->get("diffuseColor") : nullptr;
    if (b == "DEFAULT" || b == "OVERALL" || !dv || dv->num.size() <= 3) return;
    Node* color = make("Color", st.material);
    color->set("color", f3(dv->num, FieldType::MFColor));
    std::vector<std::int32_t> ci = ints(n, "coordIndex"), mi = ints(n, "materialIndex");
    bool per_vertex = b == "PER_VERTEX" || b == "PER_VERTEX_INDEXED";
    bool indexed = b.size() > 8 && b.compare(b.size() - 8, 8, "_INDEXED") == 0;
    if (lines && (b == "PER_PART" || b == "PER_PART_INDEXED"))
      warn(n, "IndexedLineSet materials per segment (PER_PART) have no VRML97 equivalent: they are used per polyline");
    g->set("colorPerVertex", FieldValue::ofBool(per_vertex));
    if (per_vertex && !indexed) {
      // Materials in order, one per vertex as the coordinate indices list them.
      std::vector<std::int32_t> seq;
      std::int32_t k = 0;
      for (std::int32_t i : ci) seq.push_back(i < 0 ? -1 : k++);
      g->set("colorIndex", FieldValue::ofInts(FieldType::MFInt32, seq));
    } else if (indexed && !mi.empty()) {
      g->set("colorIndex", FieldValue::ofInts(FieldType::MFInt32, mi));
    }
    g->set("color", FieldValue::ofNodes(FieldType::SFNode, {color}));
  }

  void bindNormals(Node* g, const V1Node* n, const State& st) {
    if (!st.normal) return;
    std::string b = binding(st.normal_binding);
    std::vector<std::int32_t> ni = ints(n, "normalIndex"), ci = ints(n, "coordIndex");
    if (b == "OVERALL") {
      warn(n, "NormalBinding OVERALL (one normal for the whole shape) has no VRML97 equivalent; normals are computed");
      return;
    }
    Node* normal = make("Normal", st.normal);
    normal->set("vector", f3(st.normal->nums("vector", {}), FieldType::MFVec3f));
    bool per_vertex = b == "DEFAULT" || b == "PER_VERTEX" || b == "PER_VERTEX_INDEXED";
    bool indexed = b == "DEFAULT" || (b.size() > 8 && b.compare(b.size() - 8, 8, "_INDEXED") == 0);
    g->set("normalPerVertex", FieldValue::ofBool(per_vertex));
    if (per_vertex && !indexed) {
      std::vector<std::int32_t> seq;
      std::int32_t k = 0;
      for (std::int32_t i : ci) seq.push_back(i < 0 ? -1 : k++);
      g->set("normalIndex", FieldValue::ofInts(FieldType::MFInt32, seq));
    } else if (indexed && !ni.empty()) {
      g->set("normalIndex", FieldValue::ofInts(FieldType::MFInt32, ni));
    }
    g->set("normal", FieldValue::ofNodes(FieldType::SFNode, {normal}));
  }

  Node* makeGeometry(const V1Node* n, const State& st) {
    const std::string t = n->spec->name;
    auto partsHas = [&](const char* p) { return !n->get("parts") || n->hasWord("parts", p) || n->hasWord("parts", "ALL"); };
    auto onlyOverall = [&]() {
      std::string b = binding(st.material_binding);
      const V1Value* dv = st.material ? st.material->get("diffuseColor") : nullptr;
      if (b != "DEFAULT" && b != "OVERALL" && dv && dv->num.size() > 3)
        warn(n, t + " with materials per part: VRML97 primitives have one material; the first is used");
    };
    if (t == "Cube") {
      onlyOverall();
      Node* b = make("Box", n);
      b->set("size", f3({n->num("width", 2), n->num("height", 2), n->num("depth", 2)}));
      return b;
    }
    if (t == "Sphere") {
      onlyOverall();
      Node* s = make("Sphere", n);
      s->set("radius", f1(n->num("radius", 1)));
      return s;
    }
    if (t == "Cone") {
      onlyOverall();
      Node* c = make("Cone", n);
      c->set("bottomRadius", f1(n->num("bottomRadius", 1)));
      c->set("height", f1(n->num("height", 2)));
      c->set("side", FieldValue::ofBool(partsHas("SIDES")));
      c->set("bottom", FieldValue::ofBool(partsHas("BOTTOM")));
      return c;
    }
    if (t == "Cylinder") {
      onlyOverall();
      Node* c = make("Cylinder", n);
      c->set("radius", f1(n->num("radius", 1)));
      c->set("height", f1(n->num("height", 2)));
      c->set("side", FieldValue::ofBool(partsHas("SIDES")));
      c->set("top", FieldValue::ofBool(partsHas("TOP")));
      c->set("bottom", FieldValue::ofBool(partsHas("BOTTOM")));
      return c;
    }
    if (t == "AsciiText") {
      Node* text = make("Text", n);
      const V1Value* s = n->get("string");
      text->set("string", FieldValue::ofStrings(FieldType::MFString, s ? s->str : std::vector<std::string>{""}));
      Node* fs = make("FontStyle", st.font ? st.font : n);
      std::string just = n->word("justification", "LEFT");
      fs->set("justify", FieldValue::ofStrings(FieldType::MFString,
                                              {just == "CENTER" ? "MIDDLE" : just == "RIGHT" ? "END" : "BEGIN"}));
      fs->set("spacing", f1(n->num("spacing", 1)));
      if (st.font) {
        fs->set("size", f1(st.font->num("size", 10)));
        fs->set("family", FieldValue::ofStrings(FieldType::MFString, {st.font->word("family", "SERIF")}));
        bool bold = st.font->hasWord("style", "BOLD"), italic = st.font->hasWord("style", "ITALIC");
        fs->set("style", FieldValue::ofStrings(FieldType::SFString,
                                              {bold && italic ? "BOLDITALIC" : bold ? "BOLD" : italic ? "ITALIC" : "PLAIN"}));
      } else {
        fs->set("size", f1(10));  // the 1.0 FontStyle default size
      }
      text->set("fontStyle", FieldValue::ofNodes(FieldType::SFNode, {fs}));
      std::vector<double> width = n->nums("width", {});
      bool any = std::any_of(width.begin(), width.end(), [](double w) { return w != 0; });
      if (any) text->set("length", f3(width, FieldType::MFFloat));
      return text;
    }
    if (t == "PointSet") {
      Node* ps = make("PointSet", n);
      std::vector<double> all = st.coord ? st.coord->nums("point", {0, 0, 0}) : std::vector<double>{0, 0, 0};
      std::int64_t count = static_cast<std::int64_t>(all.size() / 3);
      std::int64_t start = std::clamp<std::int64_t>(static_cast<std::int64_t>(n->num("startIndex", 0)), 0, count);
      std::int64_t num = static_cast<std::int64_t>(n->num("numPoints", -1));
      std::int64_t stop = num < 0 ? count : std::min(count, start + num);
      if (start == 0 && stop == count) {
        ps->set("coord", FieldValue::ofNodes(FieldType::SFNode, {coordinate(st.coord)}));
      } else {
        Node* c = make("Coordinate", st.coord ? st.coord : n);
        std::vector<double> part(all.begin() + start * 3, all.begin() + stop * 3);
        c->set("point", f3(part, FieldType::MFVec3f));
        ps->set("coord", FieldValue::ofNodes(FieldType::SFNode, {c}));
      }
      std::string b = binding(st.material_binding);
      const V1Value* dv = st.material ? st.material->get("diffuseColor") : nullptr;
      if ((b == "PER_VERTEX" || b == "PER_PART" || b == "PER_FACE") && dv && dv->num.size() > 3) {
        std::vector<double> cols(dv->num.begin() + std::min<std::size_t>(dv->num.size(), static_cast<std::size_t>(start) * 3),
                                 dv->num.end());
        cols.resize(static_cast<std::size_t>(stop - start) * 3, cols.size() >= 3 ? cols[cols.size() - 1] : 0.8);
        Node* color = make("Color", st.material);
        color->set("color", f3(cols, FieldType::MFColor));
        ps->set("color", FieldValue::ofNodes(FieldType::SFNode, {color}));
      }
      return ps;
    }
    // IndexedFaceSet / IndexedLineSet
    bool lines = t == "IndexedLineSet";
    Node* g = make(t.c_str(), n);
    g->set("coord", FieldValue::ofNodes(FieldType::SFNode, {coordinate(st.coord)}));
    g->set("coordIndex", FieldValue::ofInts(FieldType::MFInt32, ints(n, "coordIndex")));
    bindColors(g, n, st, lines);
    if (!lines) {
      bindNormals(g, n, st);
      if (st.texcoord) {
        Node* tc = make("TextureCoordinate", st.texcoord);
        tc->set("point", f3(st.texcoord->nums("point", {0, 0}), FieldType::MFVec2f));
        g->set("texCoord", FieldValue::ofNodes(FieldType::SFNode, {tc}));
        std::vector<std::int32_t> ti = ints(n, "textureCoordIndex");
        if (!ti.empty()) g->set("texCoordIndex", FieldValue::ofInts(FieldType::MFInt32, ti));
      }
      // ShapeHints (defaults: UNKNOWN_ORDERING, UNKNOWN_SHAPE_TYPE, CONVEX, creaseAngle 0.5).
      const V1Node* h = st.hints;
      std::string order = h ? h->word("vertexOrdering", "UNKNOWN_ORDERING") : "UNKNOWN_ORDERING";
      std::string shape = h ? h->word("shapeType", "UNKNOWN_SHAPE_TYPE") : "UNKNOWN_SHAPE_TYPE";
      std::string face = h ? h->word("faceType", "CONVEX") : "CONVEX";
      g->set("ccw", FieldValue::ofBool(order != "CLOCKWISE"));
      g->set("solid", FieldValue::ofBool(shape == "SOLID" && order != "UNKNOWN_ORDERING"));
      g->set("convex", FieldValue::ofBool(face != "UNKNOWN_FACE_TYPE"));
      g->set("creaseAngle", f1(h ? h->num("creaseAngle", 0.5) : 0.5));
    }
    return g;
  }

  Scene& out_;
  DiagnosticSink& sink_;
  std::deque<Container> conts_;
  std::vector<const V1Node*> stack_;
  std::set<const V1Node*> named_;
  std::set<std::string> used_names_;
  std::map<const V1Node*, Node*> material_of_, coord_of_;
};

}  // namespace

bool isVrml1(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text.substr(0, 16) == "#VRML V1.0 ascii";
}

std::unique_ptr<Scene> parseVrml1(std::string_view text, const std::string& file_name, const Vrml1Options& options,
                                  DiagnosticSink& sink) {
  auto scene = std::make_unique<Scene>();
  scene->file = internFileName(file_name);
  if (text.size() > std::numeric_limits<std::uint32_t>::max()) {
    sink.error(SourceLoc{scene->file, 0, 0}, "input is larger than 4 GiB");
    return scene;
  }
  Reader reader(text, file_name, options, sink);
  std::vector<V1Node*> roots = reader.readFile();
  Mapper mapper(*scene, sink);
  mapper.run(roots);
  scene->header_rest = "";
  return scene;
}

}  // namespace iface
