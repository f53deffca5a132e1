#include "iface/scene/stats.h"

#include <unordered_set>

#include "iface/base/text.h"

namespace iface {

namespace {

class Counter {
 public:
  explicit Counter(SceneStats& s) : s_(s) {}

  void scope(const Scope& sc) {
    for (const Statement& st : sc.statements) statement(st);
  }

 private:
  void statement(const Statement& st) {
    switch (st.kind) {
      case Statement::Kind::kNode: ref(st.node); break;
      case Statement::Kind::kRoute: ++s_.route; break;
      case Statement::Kind::kProto: proto(*st.proto); break;
    }
  }

  void proto(const ProtoDecl& p) {
    if (p.is_extern) {
      ++s_.externproto;
      return;
    }
    ++s_.proto;
    for (const FieldDecl& d : p.type.fields)
      if (d.default_value.storage() == Storage::kNode)
        for (const Node* c : d.default_value.nodes())
          if (c) ref(c);
    scope(p.body);
  }

  void ref(const Node* n) {
    if (!seen_.insert(n).second) {
      ++s_.use;
      return;
    }
    ++s_.nodes;
    ++s_.nodes_by_type[n->type->name];
    if (!n->def_name.empty()) ++s_.def;
    if (n->isScript()) ++s_.script;
    if (n->type->builtin) {
      if (n->type->name == "Coordinate") s_.coordinate_points += n->value("point").elementCount();
      if (n->type->name == "IndexedFaceSet") s_.faces += countFaces(n->value("coordIndex").ints());
    }
    std::size_t next_inner = 0;
    for (std::size_t i = 0; i <= n->entries.size(); ++i) {
      while (next_inner < n->inner.size() && n->inner[next_inner].first == i) statement(n->inner[next_inner++].second);
      if (i == n->entries.size()) break;
      const FieldEntry& e = n->entries[i];
      if (e.is_ref.empty() && e.value.storage() == Storage::kNode)
        for (const Node* c : e.value.nodes())
          if (c) ref(c);
    }
  }

  // Clause 6.23: polygons are separated by -1; the last one may end without it.
  static std::uint64_t countFaces(const std::vector<std::int32_t>& idx) {
    std::uint64_t faces = 0;
    bool open = false;
    for (std::int32_t i : idx) {
      if (i < 0) {
        if (open) ++faces;
        open = false;
      } else {
        open = true;
      }
    }
    return faces + (open ? 1 : 0);
  }

  SceneStats& s_;
  std::unordered_set<const Node*> seen_;
};

}  // namespace

SceneStats computeStats(const Scene& scene) {
  SceneStats s;
  Counter c(s);
  c.scope(scene.root);
  return s;
}

std::string statsToJson(const SceneStats& s) {
  std::string o = "{\n  \"nodes\": ";
  appendInt(o, static_cast<std::int64_t>(s.nodes));
  o += ",\n  \"nodes_by_type\": {";
  bool first = true;
  for (const auto& [name, count] : s.nodes_by_type) {
    o += first ? "\n    " : ",\n    ";
    first = false;
    appendJsonString(o, name);
    o += ": ";
    appendInt(o, static_cast<std::int64_t>(count));
  }
  o += first ? "},\n" : "\n  },\n";
  auto field = [&](const char* k, std::uint64_t v, bool last = false) {
    o += "  \"";
    o += k;
    o += "\": ";
    appendInt(o, static_cast<std::int64_t>(v));
    o += last ? "\n" : ",\n";
  };
  field("DEF", s.def);
  field("USE", s.use);
  field("PROTO", s.proto);
  field("EXTERNPROTO", s.externproto);
  field("ROUTE", s.route);
  field("Script", s.script);
  field("coordinate_points", s.coordinate_points);
  field("faces", s.faces, true);
  o += "}\n";
  return o;
}

}  // namespace iface
