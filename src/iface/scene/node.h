// The scene model: node types (the 54 built-in ones and PROTO-declared ones), nodes, PROTO and
// EXTERNPROTO declarations, ROUTEs, and the Scene that owns them all.
//
// The model keeps what a faithful rewrite needs (clause 4 and Annex A): DEF names, USE sharing (a
// USE is the same Node* in a second place), the order of statements, PROTO declarations and
// instances unexpanded, IS bindings, Script interfaces and source, and numbers as typed.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "iface/base/diagnostics.h"
#include "iface/scene/field.h"

namespace iface {

class Node;
struct ProtoDecl;
struct Route;

// The node categories that SFNode/MFNode fields accept (clause 4.6.5 and the node reference).
// A built-in type belongs to one class (MovieTexture to two); a PROTO type has the class of the
// first node of its body; an EXTERNPROTO type that was not resolved is accepted anywhere.
enum NodeClass : std::uint32_t {
  kClassNone = 0,
  kClassChild = 1u << 0,
  kClassGeometry = 1u << 1,
  kClassAppearance = 1u << 2,
  kClassMaterial = 1u << 3,
  kClassTexture = 1u << 4,
  kClassTextureTransform = 1u << 5,
  kClassCoordinate = 1u << 6,
  kClassColor = 1u << 7,
  kClassNormal = 1u << 8,
  kClassTextureCoordinate = 1u << 9,
  kClassFontStyle = 1u << 10,
  kClassAudioSource = 1u << 11,
  kClassAny = 0xffffffffu,
};
std::string describeNodeClass(std::uint32_t mask);  // "a geometry node", "a child node", ...

// One field or event of a node interface.
struct FieldDecl {
  std::string name;
  FieldType type = FieldType::SFBool;
  Access access = Access::kField;
  FieldValue default_value;                // for field/exposedField; unused for events
  std::uint32_t accepts = kClassAny;       // for SFNode/MFNode: the node classes allowed
  SourceLoc loc;                           // where declared (PROTO/EXTERNPROTO/Script), else none
  bool has_default = true;                 // false for EXTERNPROTO declarations (no value given)
};

class NodeType {
 public:
  std::string name;
  std::vector<FieldDecl> fields;
  std::uint32_t node_class = kClassNone;   // the class this type's instances belong to
  ProtoDecl* proto = nullptr;              // PROTO/EXTERNPROTO types; nullptr for built-ins
  bool builtin = false;

  // Index of the field/event with exactly this name, or -1.
  int find(std::string_view name) const;
  // Index of the eventIn named `name` (an eventIn, or an exposedField as `x` or `set_x`), or -1.
  int findEventIn(std::string_view name) const;
  // Index of the eventOut named `name` (an eventOut, or an exposedField as `x` or `x_changed`), or -1.
  int findEventOut(std::string_view name) const;
};

// The 54 built-in node types, generated from vrml97-nodes.tsv. Never null for a standard name.
const NodeType* builtinNodeType(std::string_view name);
const std::vector<const NodeType*>& builtinNodeTypes();

// A field entry written in a node body: `name value`, `name IS protoField`, or (Script only) an
// interface declaration `eventIn SFBool name`, `field SFFloat name 1`, `eventOut T name IS x`.
struct FieldEntry {
  std::uint32_t index = 0;  // into Node::decl(): the type's fields, then the Script's own declarations
  SourceLoc loc;            // position of the field name
  bool declaration = false; // a Script interface declaration
  std::string is_ref;       // non-empty: bound by IS to this interface field of the enclosing PROTO
  FieldValue value;         // the value (field/exposedField written with a value)
  std::string comment;      // comment lines written just before the entry (kept by the writer)
};

struct Statement {
  enum class Kind : std::uint8_t { kNode, kProto, kRoute };
  Kind kind = Kind::kNode;
  Node* node = nullptr;        // kNode
  ProtoDecl* proto = nullptr;  // kProto (PROTO or EXTERNPROTO)
  Route* route = nullptr;      // kRoute
};

class Node {
 public:
  const NodeType* type = nullptr;
  std::string def_name;  // empty when the node has no DEF name
  SourceLoc loc;         // position of the node's type name
  std::vector<FieldEntry> entries;        // in source order
  std::vector<FieldDecl> script_fields;   // a Script's own interface, in declaration order
  // ROUTE and PROTO statements written inside this node's body (Annex A nodeBodyElement), each
  // with the number of entries that preceded it.
  std::vector<std::pair<std::uint32_t, Statement>> inner;
  std::string comment;   // comment lines written just before the node

  // The interface: the type's fields followed by the Script's own declarations.
  std::uint32_t interfaceSize() const;
  const FieldDecl& decl(std::uint32_t index) const;
  int findField(std::string_view name) const;
  int findEventIn(std::string_view name) const;
  int findEventOut(std::string_view name) const;

  // The entry written for this interface index (the last one if written twice), or nullptr.
  const FieldEntry* entry(std::uint32_t index) const;
  FieldEntry* entry(std::uint32_t index);
  // The value written for a field, or nullptr when the field is not written (or bound by IS).
  const FieldValue* get(std::string_view name) const;
  // The written value, else the interface default. Precondition: the field exists.
  const FieldValue& value(std::string_view name) const;
  // Sets (or adds) the value of a field; returns false when the node has no such field.
  bool set(std::string_view name, FieldValue v);
  // Convenience: the SFNode field's node (written or default), or nullptr.
  Node* child(std::string_view name) const;

  bool isProtoInstance() const { return type && type->proto; }
  bool isScript() const;
};

struct Route {
  std::string from_node, from_event, to_node, to_event;
  Node* from = nullptr;  // resolved at parse time (nullptr when the name was unknown)
  Node* to = nullptr;
  SourceLoc loc;          // position of the ROUTE keyword
  SourceLoc from_loc, to_loc;
  std::string comment;
};

// A sequence of statements with its own DEF and PROTO namespace: the file itself or a PROTO body.
struct Scope {
  std::vector<Statement> statements;
  // The root nodes (statements of kind kNode), in order.
  std::vector<Node*> rootNodes() const;
};

struct ProtoDecl {
  std::string name;
  SourceLoc loc;
  bool is_extern = false;
  NodeType type;                  // the interface; type.proto == this
  Scope body;                     // PROTO: its statements (the first node is the one it stands for)
  std::vector<std::string> urls;  // EXTERNPROTO url list
  // EXTERNPROTO resolution: the PROTO it names in a local file (owned by Scene::externals).
  const ProtoDecl* resolved = nullptr;
  std::string resolved_url;       // which url of the list resolved
  std::string comment;

  // The first node of the body (PROTO), or of the resolved PROTO's body; nullptr when unknown.
  const Node* firstBodyNode() const;
};

// What a lenient read (ParseOptions::lenient) skipped: each item is also a warning at `loc`.
struct DroppedItem {
  enum class Kind : std::uint8_t { kNode, kField, kValue, kRoute, kStatement };
  Kind kind = Kind::kNode;
  std::string name;       // node type, field name, or "ROUTE A.x TO B.y"
  std::string extension;  // the extension set the name belongs to, when recognised ("Cortona", ...)
  SourceLoc loc;
};

// Owns every node, PROTO declaration and ROUTE of one file (and of the files it pulled in).
class Scene {
 public:
  Scene() = default;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  Scene(Scene&&) = default;
  Scene& operator=(Scene&&) = default;

  FileId file = 0;
  std::string header_rest;        // text after "#VRML V2.0 utf8" on the header line
  bool had_header = true;
  Scope root;
  std::string trailing_comment;   // comments after the last statement

  Node* newNode(const NodeType* type);
  ProtoDecl* newProto();
  Route* newRoute();

  // Files read on behalf of this one (EXTERNPROTO targets, Inlines loaded on request).
  std::vector<std::unique_ptr<Scene>> externals;
  // Inline nodes whose url was loaded: the Inline node and the scene it loaded.
  std::vector<std::pair<const Node*, const Scene*>> inlined;
  // Lenient reads: everything skipped, in this file and the files it pulled in.
  std::vector<DroppedItem> dropped;

  std::size_t nodeCount() const { return nodes_.size(); }
  const std::deque<Node>& allNodes() const { return nodes_; }

 private:
  std::deque<Node> nodes_;
  std::deque<ProtoDecl> protos_;
  std::deque<Route> routes_;
};

// Calls f(Node*) for every node reachable from the scope's statements, each node once (USE'd
// nodes are visited at their first occurrence), depth first in document order. PROTO bodies and
// PROTO default values are included when with_protos is true.
void forEachNode(const Scope& scope, bool with_protos, const std::function<void(Node*)>& f);

}  // namespace iface
