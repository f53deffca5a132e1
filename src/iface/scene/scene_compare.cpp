#include "iface/scene/scene_compare.h"

#include <unordered_map>

namespace iface {

namespace {

class Comparer {
 public:
  Comparer(std::string* why, CompareOptions opts) : why_(why), opts_(opts) {}

  bool fail(const std::string& msg) {
    if (why_ && why_->empty()) *why_ = msg;
    return false;
  }

  static std::string where(const Node* n) {
    std::string s = n->type ? n->type->name : "?";
    if (!n->def_name.empty()) s += " '" + n->def_name + "'";
    s += " at line " + std::to_string(n->loc.line);
    return s;
  }

  bool value(const FieldValue& a, const FieldValue& b, const std::string& ctx) {
    if (a.type() != b.type()) return fail(ctx + ": field types differ");
    if (a.storage() != Storage::kNode) {
      if (!a.sameScalars(b)) return fail(ctx + ": values differ");
      return true;
    }
    const auto& na = a.nodes();
    const auto& nb = b.nodes();
    if (na.size() != nb.size()) return fail(ctx + ": node counts differ");
    for (std::size_t i = 0; i < na.size(); ++i) {
      if (!na[i] || !nb[i]) {
        if (na[i] != nb[i] && (na[i] == nullptr || nb[i] == nullptr)) return fail(ctx + ": NULL vs node");
        continue;
      }
      if (!node(na[i], nb[i])) return false;
    }
    return true;
  }

  bool decls(const std::vector<FieldDecl>& a, const std::vector<FieldDecl>& b, const std::string& ctx) {
    if (a.size() != b.size()) return fail(ctx + ": interface sizes differ");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const FieldDecl& x = a[i];
      const FieldDecl& y = b[i];
      std::string c = ctx + " interface '" + x.name + "'";
      if (x.name != y.name || x.type != y.type || x.access != y.access || x.has_default != y.has_default)
        return fail(c + ": declarations differ");
      if (x.has_default && (x.access == Access::kField || x.access == Access::kExposedField))
        if (!value(x.default_value, y.default_value, c)) return false;
    }
    return true;
  }

  bool node(const Node* a, const Node* b) {
    auto it = map_.find(a);
    if (it != map_.end()) {
      if (it->second != b) return fail("sharing differs at " + where(a) + " (USE of a different node)");
      return true;
    }
    auto rit = rmap_.find(b);
    if (rit != rmap_.end()) return fail("sharing differs at " + where(a) + " (node is a USE in the other scene)");
    map_.emplace(a, b);
    rmap_.emplace(b, a);
    std::string ctx = where(a);
    if (a->type->name != b->type->name) return fail(ctx + ": node types differ (" + b->type->name + ")");
    if ((a->type->proto == nullptr) != (b->type->proto == nullptr)) return fail(ctx + ": built-in vs PROTO type");
    if (a->def_name != b->def_name) return fail(ctx + ": DEF names differ ('" + b->def_name + "')");
    if (opts_.comments && a->comment != b->comment) return fail(ctx + ": comments differ");
    if (!decls(a->script_fields, b->script_fields, ctx)) return false;
    if (a->entries.size() != b->entries.size()) return fail(ctx + ": number of fields written differs");
    for (std::size_t i = 0; i < a->entries.size(); ++i) {
      const FieldEntry& x = a->entries[i];
      const FieldEntry& y = b->entries[i];
      const std::string& fname = a->decl(x.index).name;
      std::string c = ctx + " field '" + fname + "'";
      if (x.index != y.index) return fail(c + ": field order differs");
      if (x.declaration != y.declaration) return fail(c + ": declaration differs");
      if (x.is_ref != y.is_ref) return fail(c + ": IS binding differs");
      if (opts_.comments && x.comment != y.comment) return fail(c + ": comments differ");
      const FieldDecl& d = a->decl(x.index);
      bool has_value = x.is_ref.empty() && (d.access == Access::kField || d.access == Access::kExposedField);
      if (has_value && !value(x.value, y.value, c)) return false;
    }
    if (a->inner.size() != b->inner.size()) return fail(ctx + ": inner statements differ");
    for (std::size_t i = 0; i < a->inner.size(); ++i) {
      if (a->inner[i].first != b->inner[i].first) return fail(ctx + ": inner statement positions differ");
      if (!statement(a->inner[i].second, b->inner[i].second)) return false;
    }
    return true;
  }

  bool route(const Route* a, const Route* b) {
    if (a->from_node != b->from_node || a->from_event != b->from_event || a->to_node != b->to_node ||
        a->to_event != b->to_event)
      return fail("ROUTE at line " + std::to_string(a->loc.line) + " differs");
    if (opts_.comments && a->comment != b->comment) return fail("ROUTE comments differ");
    return true;
  }

  bool proto(const ProtoDecl* a, const ProtoDecl* b) {
    std::string ctx = std::string(a->is_extern ? "EXTERNPROTO " : "PROTO ") + a->name;
    if (a->name != b->name || a->is_extern != b->is_extern) return fail(ctx + ": declarations differ");
    if (opts_.comments && a->comment != b->comment) return fail(ctx + ": comments differ");
    if (a->urls != b->urls) return fail(ctx + ": url lists differ");
    if (!decls(a->type.fields, b->type.fields, ctx)) return false;
    return scope(a->body, b->body, ctx + " body");
  }

  bool statement(const Statement& a, const Statement& b) {
    if (a.kind != b.kind) return fail("statement kinds differ");
    switch (a.kind) {
      case Statement::Kind::kNode: return node(a.node, b.node);
      case Statement::Kind::kProto: return proto(a.proto, b.proto);
      case Statement::Kind::kRoute: return route(a.route, b.route);
    }
    return true;
  }

  bool scope(const Scope& a, const Scope& b, const std::string& ctx) {
    if (a.statements.size() != b.statements.size())
      return fail(ctx + ": statement counts differ (" + std::to_string(a.statements.size()) + " vs " +
                  std::to_string(b.statements.size()) + ")");
    for (std::size_t i = 0; i < a.statements.size(); ++i)
      if (!statement(a.statements[i], b.statements[i])) return false;
    return true;
  }

 private:
  std::string* why_;
  CompareOptions opts_;
  std::unordered_map<const Node*, const Node*> map_, rmap_;
};

}  // namespace

bool scenesEqual(const Scene& a, const Scene& b, std::string* why, CompareOptions opts) {
  Comparer c(why, opts);
  if (a.header_rest != b.header_rest) return c.fail("header lines differ");
  if (opts.comments && a.trailing_comment != b.trailing_comment) return c.fail("trailing comments differ");
  return c.scope(a.root, b.root, "scene");
}

}  // namespace iface
