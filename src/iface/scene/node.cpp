#include "iface/scene/node.h"

#include <cstdint>
#include <cstdio>
#include <mutex>
#include <set>
#include <unordered_map>

#include "iface/scene/builtin_table.h"
#include "iface/scene/field_key.h"

namespace iface {

namespace {

// Node reference clause 6: which category each built-in node belongs to. (The table of fields is
// generated; this classification is not in it.)
std::uint32_t classOfBuiltin(std::string_view n) {
  static const std::unordered_map<std::string_view, std::uint32_t> kClasses = {
      {"Box", kClassGeometry}, {"Cone", kClassGeometry}, {"Cylinder", kClassGeometry},
      {"ElevationGrid", kClassGeometry}, {"Extrusion", kClassGeometry},
      {"IndexedFaceSet", kClassGeometry}, {"IndexedLineSet", kClassGeometry},
      {"PointSet", kClassGeometry}, {"Sphere", kClassGeometry}, {"Text", kClassGeometry},
      {"Appearance", kClassAppearance}, {"Material", kClassMaterial},
      {"ImageTexture", kClassTexture}, {"PixelTexture", kClassTexture},
      {"MovieTexture", kClassTexture | kClassAudioSource}, {"AudioClip", kClassAudioSource},
      {"TextureTransform", kClassTextureTransform}, {"Coordinate", kClassCoordinate},
      {"Color", kClassColor}, {"Normal", kClassNormal},
      {"TextureCoordinate", kClassTextureCoordinate}, {"FontStyle", kClassFontStyle},
  };
  auto it = kClasses.find(n);
  return it == kClasses.end() ? kClassChild : it->second;
}

// Which classes an SFNode/MFNode field of a built-in node accepts, by field name (the names are
// used consistently across clause 6).
std::uint32_t acceptsForField(std::string_view field) {
  static const std::unordered_map<std::string_view, std::uint32_t> kAccepts = {
      {"children", kClassChild}, {"addChildren", kClassChild}, {"removeChildren", kClassChild},
      {"level", kClassChild}, {"choice", kClassChild}, {"proxy", kClassChild},
      {"geometry", kClassGeometry}, {"appearance", kClassAppearance}, {"material", kClassMaterial},
      {"texture", kClassTexture}, {"textureTransform", kClassTextureTransform},
      {"coord", kClassCoordinate}, {"color", kClassColor}, {"normal", kClassNormal},
      {"texCoord", kClassTextureCoordinate}, {"fontStyle", kClassFontStyle},
      {"source", kClassAudioSource},
  };
  auto it = kAccepts.find(field);
  return it == kAccepts.end() ? kClassAny : it->second;
}

struct BuiltinRegistry {
  std::vector<NodeType> types;
  std::vector<const NodeType*> pointers;
  std::unordered_map<std::string_view, const NodeType*> by_name;
  BuiltinRegistry() {
    detail::buildBuiltinNodeTypes(types);
    for (NodeType& t : types) t.node_class = classOfBuiltin(t.name);
    for (const NodeType& t : types) {
      pointers.push_back(&t);
      by_name.emplace(t.name, &t);
    }
  }
};

const BuiltinRegistry& registry() {
  static const BuiltinRegistry r;
  return r;
}

bool startsWith(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }
bool endsWith(std::string_view s, std::string_view p) {
  return s.size() >= p.size() && s.substr(s.size() - p.size()) == p;
}

int findIn(const std::vector<FieldDecl>& fields, std::string_view name) {
  for (std::size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == name) return static_cast<int>(i);
  return -1;
}

// Clause 4.7: an exposedField `x` also answers to the eventIn `set_x` and the eventOut `x_changed`.
int findEventInIn(const std::vector<FieldDecl>& fields, std::string_view name) {
  int i = findIn(fields, name);
  if (i >= 0 && (fields[i].access == Access::kEventIn || fields[i].access == Access::kExposedField)) return i;
  if (startsWith(name, "set_")) {
    int j = findIn(fields, name.substr(4));
    if (j >= 0 && fields[j].access == Access::kExposedField) return j;
  }
  return -1;
}

int findEventOutIn(const std::vector<FieldDecl>& fields, std::string_view name) {
  int i = findIn(fields, name);
  if (i >= 0 && (fields[i].access == Access::kEventOut || fields[i].access == Access::kExposedField)) return i;
  if (endsWith(name, "_changed")) {
    int j = findIn(fields, name.substr(0, name.size() - 8));
    if (j >= 0 && fields[j].access == Access::kExposedField) return j;
  }
  return -1;
}

}  // namespace

namespace detail {
void addBuiltinField(NodeType& t, const char* name, FieldType type, Access access, FieldValue def) {
  FieldDecl d;
  d.name = name;
  d.type = type;
  d.access = access;
  d.default_value = std::move(def);
  if (storageOf(type) == Storage::kNode) d.accepts = acceptsForField(d.name);
  t.fields.push_back(std::move(d));
}
}  // namespace detail

std::string describeNodeClass(std::uint32_t mask) {
  if (mask == kClassAny) return "any node";
  struct Name {
    std::uint32_t bit;
    const char* text;
  };
  static const Name kNames[] = {
      {kClassChild, "a child node (grouping, Shape, light, sensor, interpolator, Script, ...)"},
      {kClassGeometry, "a geometry node"},
      {kClassAppearance, "an Appearance node"},
      {kClassMaterial, "a Material node"},
      {kClassTexture, "a texture node (ImageTexture, PixelTexture, MovieTexture)"},
      {kClassTextureTransform, "a TextureTransform node"},
      {kClassCoordinate, "a Coordinate node"},
      {kClassColor, "a Color node"},
      {kClassNormal, "a Normal node"},
      {kClassTextureCoordinate, "a TextureCoordinate node"},
      {kClassFontStyle, "a FontStyle node"},
      {kClassAudioSource, "a sound source (AudioClip, MovieTexture)"},
  };
  std::string out;
  for (const Name& n : kNames) {
    if (mask & n.bit) {
      if (!out.empty()) out += " or ";
      out += n.text;
    }
  }
  return out.empty() ? "no node" : out;
}

int NodeType::find(std::string_view n) const { return findIn(fields, n); }
int NodeType::findEventIn(std::string_view n) const { return findEventInIn(fields, n); }
int NodeType::findEventOut(std::string_view n) const { return findEventOutIn(fields, n); }

const NodeType* builtinNodeType(std::string_view name) {
  const auto& r = registry();
  auto it = r.by_name.find(name);
  return it == r.by_name.end() ? nullptr : it->second;
}

const std::vector<const NodeType*>& builtinNodeTypes() { return registry().pointers; }

std::uint32_t Node::interfaceSize() const {
  return static_cast<std::uint32_t>(type->fields.size() + script_fields.size());
}

const FieldDecl& Node::decl(std::uint32_t index) const {
  if (index < type->fields.size()) return type->fields[index];
  return script_fields[index - type->fields.size()];
}

int Node::findField(std::string_view name) const {
  int i = type->find(name);
  if (i >= 0) return i;
  int j = findIn(script_fields, name);
  return j < 0 ? -1 : static_cast<int>(type->fields.size()) + j;
}

int Node::findEventIn(std::string_view name) const {
  int i = type->findEventIn(name);
  if (i >= 0) return i;
  int j = findEventInIn(script_fields, name);
  return j < 0 ? -1 : static_cast<int>(type->fields.size()) + j;
}

int Node::findEventOut(std::string_view name) const {
  int i = type->findEventOut(name);
  if (i >= 0) return i;
  int j = findEventOutIn(script_fields, name);
  return j < 0 ? -1 : static_cast<int>(type->fields.size()) + j;
}

const FieldEntry* Node::entry(std::uint32_t index) const {
  for (auto it = entries.rbegin(); it != entries.rend(); ++it)
    if (it->index == index) return &*it;
  return nullptr;
}

FieldEntry* Node::entry(std::uint32_t index) {
  for (auto it = entries.rbegin(); it != entries.rend(); ++it)
    if (it->index == index) return &*it;
  return nullptr;
}

const FieldValue* Node::get(std::string_view name) const {
  int i = findField(name);
  if (i < 0) return nullptr;
  const FieldEntry* e = entry(static_cast<std::uint32_t>(i));
  if (!e || !e->is_ref.empty()) return nullptr;
  const FieldDecl& d = decl(static_cast<std::uint32_t>(i));
  if (d.access == Access::kEventIn || d.access == Access::kEventOut) return nullptr;
  return &e->value;
}

namespace {

std::mutex& unknownFieldMutex() {
  static std::mutex m;
  return m;
}

UnknownFieldHandler& unknownFieldHandler() {
  static UnknownFieldHandler h;
  return h;
}

// The default: say it once per (type, name) on stderr. A library cannot know its caller's
// diagnostics, and a silent empty value is what hid misspelt names before.
void reportUnknownFieldOnce(std::string_view type, std::string_view name) {
  static std::set<std::string> seen;
  std::string key = std::string(type) + "." + std::string(name);
  if (!seen.insert(key).second) return;
  std::fprintf(stderr, "iface: internal error: Node::value(\"%s\"): %s has no field of that name\n",
               std::string(name).c_str(), std::string(type).c_str());
}

}  // namespace

UnknownFieldHandler setUnknownFieldHandler(UnknownFieldHandler handler) {
  std::lock_guard<std::mutex> lock(unknownFieldMutex());
  std::swap(unknownFieldHandler(), handler);
  return handler;
}

const FieldValue& Node::value(std::string_view name) const {
  if (const FieldValue* v = get(name)) return *v;
  int i = findField(name);
  if (i < 0) {
    // A field the node's type does not have: a misspelt name in the calling code (the parser
    // never asks for one). Reported, never silent; the value is empty. Code that asks about
    // fields a type may lack uses findField or get.
    std::string_view type_name = type ? std::string_view(type->name) : std::string_view("<no type>");
    {
      std::lock_guard<std::mutex> lock(unknownFieldMutex());
      if (unknownFieldHandler()) unknownFieldHandler()(type_name, name);
      else reportUnknownFieldOnce(type_name, name);
    }
    static const FieldValue kEmpty;
    return kEmpty;
  }
  return decl(static_cast<std::uint32_t>(i)).default_value;
}

const FieldValue& fieldValue(const Node& node, const FieldKey& key) {
  const NodeType* t = node.type;
  if (!t || !t->builtin || t->name != key.node_type || key.index >= t->fields.size()) return node.value(key.name);
  const FieldEntry* e = node.entry(key.index);
  if (e && e->is_ref.empty() && !e->declaration) return e->value;
  return t->fields[key.index].default_value;
}

bool Node::set(std::string_view name, FieldValue v) {
  int i = findField(name);
  if (i < 0) return false;
  FieldEntry* e = entry(static_cast<std::uint32_t>(i));
  if (!e) {
    entries.emplace_back();
    e = &entries.back();
    e->index = static_cast<std::uint32_t>(i);
  }
  e->is_ref.clear();
  e->value = std::move(v);
  return true;
}

Node* Node::child(std::string_view name) const {
  const FieldValue& v = value(name);
  if (v.type() != FieldType::SFNode) return nullptr;
  return v.asNode();
}

bool Node::isScript() const { return type && type->builtin && type->name == "Script"; }

std::vector<Node*> Scope::rootNodes() const {
  std::vector<Node*> out;
  for (const Statement& s : statements)
    if (s.kind == Statement::Kind::kNode) out.push_back(s.node);
  return out;
}

const Node* ProtoDecl::firstBodyNode() const {
  const ProtoDecl* p = this;
  for (int depth = 0; p && depth < 64; ++depth) {
    if (!p->is_extern) {
      for (const Statement& s : p->body.statements)
        if (s.kind == Statement::Kind::kNode) return s.node;
      return nullptr;
    }
    p = p->resolved;
  }
  return nullptr;
}

Node* Scene::newNode(const NodeType* t) {
  Node& n = nodes_.emplace_back();
  n.type = t;
  return &n;
}

ProtoDecl* Scene::newProto() {
  ProtoDecl& p = protos_.emplace_back();
  p.type.proto = &p;
  return &p;
}

Route* Scene::newRoute() { return &routes_.emplace_back(); }

namespace {
// The nodes a walk has seen: open addressing on the pointer, no allocation per node (a
// std::unordered_set allocated one per insert, and the walks run over every node of a scene
// several times per conversion).
class NodeSet {
 public:
  // True when `n` was not in the set.
  bool insert(const Node* n) {
    if (2 * (count_ + 1) > table_.size()) grow();
    std::size_t i = slot(n);
    while (table_[i]) {
      if (table_[i] == n) return false;
      i = (i + 1) & (table_.size() - 1);
    }
    table_[i] = n;
    ++count_;
    return true;
  }

 private:
  std::size_t slot(const Node* n) const {
    auto h = static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(n)) * 0x9e3779b97f4a7c15ull;
    return static_cast<std::size_t>(h >> 32) & (table_.size() - 1);
  }
  void grow() {
    std::vector<const Node*> old = std::move(table_);
    table_.assign(old.empty() ? 1024 : 2 * old.size(), nullptr);
    count_ = 0;
    for (const Node* n : old)
      if (n) insert(n);
  }
  std::vector<const Node*> table_;
  std::size_t count_ = 0;
};

void visitNode(Node* n, bool with_protos, NodeSet& seen,
               const std::function<void(Node*)>& f);

void visitScope(const Scope& s, bool with_protos, NodeSet& seen,
                const std::function<void(Node*)>& f);

void visitProto(const ProtoDecl* p, bool with_protos, NodeSet& seen,
                const std::function<void(Node*)>& f) {
  if (!with_protos || p->is_extern) return;
  for (const FieldDecl& d : p->type.fields)
    if (d.default_value.storage() == Storage::kNode)
      for (Node* c : d.default_value.nodes())
        if (c) visitNode(c, with_protos, seen, f);
  visitScope(p->body, with_protos, seen, f);
}

void visitNode(Node* n, bool with_protos, NodeSet& seen,
               const std::function<void(Node*)>& f) {
  // An explicit stack would avoid deep recursion, but parse depth is already capped (parser
  // limits), so recursion depth here is bounded by the same limit.
  if (!seen.insert(n)) return;
  f(n);
  std::size_t next_inner = 0;
  for (std::size_t i = 0; i <= n->entries.size(); ++i) {
    while (next_inner < n->inner.size() && n->inner[next_inner].first == i) {
      const Statement& st = n->inner[next_inner].second;
      if (st.kind == Statement::Kind::kProto) visitProto(st.proto, with_protos, seen, f);
      ++next_inner;
    }
    if (i == n->entries.size()) break;
    const FieldEntry& e = n->entries[i];
    if (e.is_ref.empty() && e.value.storage() == Storage::kNode)
      for (Node* c : e.value.nodes())
        if (c) visitNode(c, with_protos, seen, f);
  }
}

void visitScope(const Scope& s, bool with_protos, NodeSet& seen,
                const std::function<void(Node*)>& f) {
  for (const Statement& st : s.statements) {
    if (st.kind == Statement::Kind::kNode) visitNode(st.node, with_protos, seen, f);
    else if (st.kind == Statement::Kind::kProto) visitProto(st.proto, with_protos, seen, f);
  }
}
}  // namespace

void forEachNode(const Scope& scope, bool with_protos, const std::function<void(Node*)>& f) {
  NodeSet seen;
  visitScope(scope, with_protos, seen, f);
}

}  // namespace iface
