#include "exporters/vrml/writer.h"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "iface/base/text.h"

namespace iface {

namespace {

class Writer {
 public:
  explicit Writer(const WriteOptions& o) : o_(o) {}

  std::string run(const Scene& s) {
    out_.reserve(estimate(s));
    out_ += "#VRML V2.0 utf8";
    if (!s.header_rest.empty()) {
      out_ += ' ';
      out_ += s.header_rest;
    }
    out_ += "\n\n";
    nameShared(s);
    scope(s.root, 0, /*top=*/true);
    if (o_.comments && !s.trailing_comment.empty()) {
      out_ += '\n';
      comment(s.trailing_comment, 0);
    }
    return std::move(out_);
  }

 private:
  // The text's size, roughly, so that the output is allocated once instead of growing by
  // doubling (a large mesh's text was copied and its pages zeroed at every growth). Unit: bytes;
  // per number about what "-0.123456 " takes, per node and field their names and layout.
  static std::size_t estimate(const Scene& s) {
    constexpr std::size_t kBytesPerNumber = 10, kBytesPerField = 32, kBytesPerNode = 48;
    std::size_t bytes = 64;
    forEachNode(s.root, true, [&](Node* n) {
      bytes += kBytesPerNode;
      for (const FieldEntry& e : n->entries) {
        bytes += kBytesPerField;
        switch (e.value.storage()) {
          case Storage::kFloat: bytes += e.value.floats().size() * kBytesPerNumber; break;
          case Storage::kDouble: bytes += e.value.doubles().size() * kBytesPerNumber; break;
          case Storage::kInt: bytes += e.value.ints().size() * kBytesPerNumber; break;
          case Storage::kString:
            for (const std::string& str : e.value.strings()) bytes += str.size() + 4;
            break;
          case Storage::kNode: break;
        }
      }
    });
    return bytes;
  }

  // Nodes that are referenced twice but have no DEF name (scenes built by code) get one, so
  // the sharing survives the round trip.
  void nameShared(const Scene& s) {
    std::unordered_map<const Node*, int> refs;
    std::unordered_set<std::string> names;
    forEachNode(s.root, true, [&](Node* n) {
      if (!n->def_name.empty()) names.insert(n->def_name);
      for (const FieldEntry& e : n->entries)
        if (e.is_ref.empty() && e.value.storage() == Storage::kNode)
          for (const Node* c : e.value.nodes())
            if (c) ++refs[c];
    });
    for (const Statement& st : s.root.statements)
      if (st.kind == Statement::Kind::kNode) ++refs[st.node];
    int counter = 0;
    for (auto& [n, count] : refs) {
      if (count > 1 && n->def_name.empty()) {
        std::string name;
        do name = "_Shared" + std::to_string(++counter);
        while (names.count(name));
        names.insert(name);
        generated_[n] = name;
      }
    }
  }

  const std::string& defName(const Node* n) {
    auto it = generated_.find(n);
    return it == generated_.end() ? n->def_name : it->second;
  }

  void indent(int level) { out_.append(static_cast<std::size_t>(level * o_.indent), ' '); }

  void comment(const std::string& c, int level) {
    if (!o_.comments || c.empty()) return;
    std::size_t start = 0;
    while (start <= c.size()) {
      std::size_t nl = c.find('\n', start);
      std::string line = c.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
      std::size_t b = line.find_first_not_of(" \t");
      indent(level);
      out_ += b == std::string::npos ? std::string("#") : line.substr(b);
      out_ += '\n';
      if (nl == std::string::npos) break;
      start = nl + 1;
    }
  }

  void scope(const Scope& sc, int level, bool top) {
    const Statement* prev = nullptr;
    for (const Statement& st : sc.statements) {
      // Top-level statements are separated by a blank line (consecutive ROUTEs stay together);
      // inside bodies they follow each other.
      bool both_routes = prev && prev->kind == Statement::Kind::kRoute && st.kind == Statement::Kind::kRoute;
      if (top && prev && !both_routes) out_ += '\n';
      prev = &st;
      statement(st, level);
    }
  }

  void statement(const Statement& st, int level) {
    switch (st.kind) {
      case Statement::Kind::kNode:
        comment(st.node->comment, level);
        indent(level);
        nodeRef(st.node, level);
        out_ += '\n';
        break;
      case Statement::Kind::kProto: proto(*st.proto, level); break;
      case Statement::Kind::kRoute: {
        const Route& r = *st.route;
        comment(r.comment, level);
        indent(level);
        out_ += "ROUTE " + r.from_node + "." + r.from_event + " TO " + r.to_node + "." + r.to_event + "\n";
        break;
      }
    }
  }

  void interfaceDecl(const FieldDecl& d, bool with_value, int level) {
    indent(level);
    out_ += accessName(d.access);
    out_ += ' ';
    out_ += fieldTypeName(d.type);
    out_ += ' ';
    out_ += d.name;
    if (with_value && (d.access == Access::kField || d.access == Access::kExposedField)) {
      out_ += ' ';
      value(d.default_value, level, d.name);
    }
    out_ += '\n';
  }

  void proto(const ProtoDecl& p, int level) {
    comment(p.comment, level);
    indent(level);
    out_ += p.is_extern ? "EXTERNPROTO " : "PROTO ";
    out_ += p.name;
    if (p.type.fields.empty()) {
      out_ += " []";
    } else {
      out_ += " [\n";
      for (const FieldDecl& d : p.type.fields) interfaceDecl(d, !p.is_extern, level + 1);
      indent(level);
      out_ += "]";
    }
    if (p.is_extern) {
      out_ += ' ';
      FieldValue urls = FieldValue::ofStrings(FieldType::MFString, p.urls);
      value(urls, level, "url");
      out_ += '\n';
      return;
    }
    if (p.body.statements.empty()) {
      out_ += " {}\n";
      return;
    }
    out_ += " {\n";
    scope(p.body, level + 1, false);
    indent(level);
    out_ += "}\n";
  }

  // Writes a node at the current position (the caller indented); no trailing newline.
  void nodeRef(const Node* n, int level) {
    if (!n) {
      out_ += "NULL";
      return;
    }
    const std::string& name = defName(n);
    if (written_.count(n)) {
      out_ += "USE ";
      out_ += name;
      return;
    }
    written_.insert(n);
    if (!name.empty()) {
      out_ += "DEF ";
      out_ += name;
      out_ += ' ';
    }
    out_ += n->type->name;
    if (n->entries.empty() && n->inner.empty()) {
      out_ += " {}";
      return;
    }
    out_ += " {\n";
    std::size_t next_inner = 0;
    for (std::size_t i = 0; i <= n->entries.size(); ++i) {
      while (next_inner < n->inner.size() && n->inner[next_inner].first == i) {
        statement(n->inner[next_inner].second, level + 1);
        ++next_inner;
      }
      if (i == n->entries.size()) break;
      entry(*n, n->entries[i], level + 1);
    }
    indent(level);
    out_ += '}';
  }

  void entry(const Node& n, const FieldEntry& e, int level) {
    const FieldDecl& d = n.decl(e.index);
    comment(e.comment, level);
    // A comment kept on an SFNode value's node goes before the field line (it cannot go mid-line).
    if (e.is_ref.empty() && e.value.type() == FieldType::SFNode) {
      const Node* c = e.value.asNode();
      if (c && !written_.count(c)) comment(c->comment, level);
    }
    indent(level);
    if (e.declaration) {
      out_ += accessName(d.access);
      out_ += ' ';
      out_ += fieldTypeName(d.type);
      out_ += ' ';
    }
    out_ += d.name;
    if (!e.is_ref.empty()) {
      out_ += " IS ";
      out_ += e.is_ref;
    } else if (d.access == Access::kField || d.access == Access::kExposedField) {
      out_ += ' ';
      value(e.value, level, d.name);
    }
    out_ += '\n';
  }

  // ---------------------------------------------------------------- values

  void scalar(const FieldValue& v, std::size_t i, std::string& s) const {
    switch (v.storage()) {
      case Storage::kFloat:
        // Packed lists drop the 0 before the point: a baked face's points and normals are mostly
        // below 1 (a ninth of a number's characters).
        if (o_.pack_numbers) appendFloatPacked(s, v.floats()[i]);
        else appendFloat(s, v.floats()[i]);
        break;
      case Storage::kDouble: appendDouble(s, v.doubles()[i]); break;
      case Storage::kInt: appendInt(s, v.ints()[i]); break;
      default: break;
    }
  }

  // One element (an SFVec3f is "x y z") into s.
  void element(const FieldValue& v, std::size_t e, std::string& s) const {
    FieldType t = v.type();
    if (storageOf(t) == Storage::kString) {
      appendQuoted(s, v.strings()[e]);
      return;
    }
    if (singleType(t) == FieldType::SFBool) {
      s += v.ints()[e] ? "TRUE" : "FALSE";
      return;
    }
    int comps = componentsPerElement(t);
    for (int c = 0; c < comps; ++c) {
      if (c) s += ' ';
      scalar(v, e * static_cast<std::size_t>(comps) + static_cast<std::size_t>(c), s);
    }
  }

  static bool isIndexField(const std::string& name) {
    return name.size() >= 5 && name.compare(name.size() - 5, 5, "Index") == 0;
  }

  void value(const FieldValue& v, int level, const std::string& field_name) {
    FieldType t = v.type();
    if (t == FieldType::SFNode) {
      nodeRef(v.asNode(), level);
      return;
    }
    if (t == FieldType::MFNode) {
      const auto& nodes = v.nodes();
      if (nodes.empty()) {
        out_ += "[]";
        return;
      }
      out_ += "[\n";
      for (const Node* c : nodes) {
        comment(c && !written_.count(c) ? c->comment : std::string(), level + 1);
        indent(level + 1);
        nodeRef(c, level + 1);
        out_ += '\n';
      }
      indent(level);
      out_ += ']';
      return;
    }
    if (t == FieldType::SFImage) {
      // width height components, then one row of pixels per line, pixels in hex (clause 5.5).
      const auto& px = v.ints();
      std::int32_t w = px[0], h = px[1];
      appendInt(out_, px[0]);
      out_ += ' ';
      appendInt(out_, px[1]);
      out_ += ' ';
      appendInt(out_, px[2]);
      std::size_t k = 3;
      for (std::int32_t row = 0; row < h && k < px.size(); ++row) {
        out_ += '\n';
        indent(level + 1);
        for (std::int32_t col = 0; col < w && k < px.size(); ++col, ++k) {
          if (col) out_ += ' ';
          appendHex(out_, static_cast<std::uint32_t>(px[k]));
        }
      }
      return;
    }
    if (!isMultiValued(t)) {
      element(v, 0, out_);
      return;
    }
    std::size_t count = v.elementCount();
    if (count == 0) {
      out_ += "[]";
      return;
    }
    // Index fields (coordIndex, ...): one polygon (up to its -1) per line.
    if (t == FieldType::MFInt32 && isIndexField(field_name) && count > 8) {
      out_ += "[\n";
      const auto& ints = v.ints();
      std::size_t i = 0;
      while (i < ints.size()) {
        indent(level + 1);
        std::size_t on_line = 0;
        for (; i < ints.size(); ++i) {
          if (on_line++) out_ += ' ';
          appendInt(out_, ints[i]);
          if (ints[i] == -1 || on_line >= 16) {
            ++i;
            break;
          }
        }
        out_ += '\n';
      }
      indent(level);
      out_ += ']';
      return;
    }
    // Short lists on one line; long ones one element per line.
    std::string line = "[ ";
    bool fits = true;
    std::size_t budget = static_cast<std::size_t>(o_.line_width);
    for (std::size_t e = 0; e < count; ++e) {
      if (e) line += isScalarList(t) && storageOf(t) != Storage::kString ? " " : ", ";
      element(v, e, line);
      if (line.size() > budget || line.find('\n') != std::string::npos) {
        fits = false;
        break;
      }
    }
    if (fits) {
      out_ += line;
      out_ += " ]";
      return;
    }
    out_ += "[\n";
    if (o_.pack_numbers && storageOf(t) != Storage::kString && singleType(t) != FieldType::SFBool) {
      // Numbers only: elements filling each line up to the width, separated by spaces (commas
      // are whitespace in VRML97, clause 5.1).
      const std::size_t width = static_cast<std::size_t>(std::max(1, o_.line_width));
      for (std::size_t e = 0; e < count;) {
        indent(level + 1);
        const std::size_t start = out_.size();
        for (bool first = true; e < count && (first || out_.size() - start < width); first = false, ++e) {
          if (!first) out_ += ' ';
          element(v, e, out_);
        }
        out_ += '\n';
      }
      indent(level);
      out_ += ']';
      return;
    }
    int per_line = isScalarList(t) && storageOf(t) != Storage::kString ? 8 : 1;
    for (std::size_t e = 0; e < count;) {
      indent(level + 1);
      for (int k = 0; k < per_line && e < count; ++k, ++e) {
        if (k) out_ += ' ';
        element(v, e, out_);
      }
      out_ += e < count ? ",\n" : "\n";
    }
    indent(level);
    out_ += ']';
  }

  static bool isScalarList(FieldType t) { return componentsPerElement(t) == 1; }

  const WriteOptions& o_;
  std::string out_;
  std::unordered_set<const Node*> written_;
  std::unordered_map<const Node*, std::string> generated_;
};

}  // namespace

std::string writeVrml(const Scene& scene, const WriteOptions& opts) {
  Writer w(opts);
  return w.run(scene);
}

}  // namespace iface
