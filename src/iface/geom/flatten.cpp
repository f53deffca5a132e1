#include "iface/geom/flatten.h"

#include <algorithm>

namespace iface {

namespace {

Vec3 vec3(const FieldValue& v) {
  const auto& f = v.floats();
  return {f[0], f[1], f[2]};
}

Quat rot(const FieldValue& v) {
  const auto& f = v.floats();
  return Quat::fromAxisAngle(f[0], f[1], f[2], f[3]);
}

class Flattener {
 public:
  Flattener(const Scene& s, const FlattenOptions& o, std::vector<DrawItem>& out) : scene_(s), opts_(o), out_(out) {}

  void node(const Node* n, const Mat4& m, int depth) {
    if (!n || depth > 1024) return;
    if (std::find(stack_.begin(), stack_.end(), n) != stack_.end()) return;  // defensive: no cycles
    const std::string& t = n->type->name;
    if (!n->type->builtin) return;  // an unexpanded PROTO instance: nothing known to draw
    if (t == "Shape") {
      DrawItem d;
      d.shape = n;
      d.geometry = n->child("geometry");
      d.world = m;
      d.ancestors = stack_;
      out_.push_back(std::move(d));
      return;
    }
    stack_.push_back(n);
    if (t == "Transform") {
      Mat4 local = transformMatrix(*n);
      children(n->value("children"), m * local, depth);
    } else if (t == "Group" || t == "Anchor" || t == "Billboard" || t == "Collision") {
      children(n->value("children"), m, depth);
    } else if (t == "Switch") {
      int which = n->value("whichChoice").asInt();
      const auto& choice = n->value("choice").nodes();
      if (which >= 0 && static_cast<std::size_t>(which) < choice.size()) node(choice[static_cast<std::size_t>(which)], m, depth + 1);
    } else if (t == "LOD") {
      const auto& level = n->value("level").nodes();
      if (!level.empty()) node(level[0], m, depth + 1);
    } else if (t == "Inline" && opts_.follow_inlines) {
      for (const auto& [inl, sub] : scene_.inlined)
        if (inl == n)
          for (const Node* r : sub->root.rootNodes()) node(r, m, depth + 1);
    }
    stack_.pop_back();
  }

  void children(const FieldValue& v, const Mat4& m, int depth) {
    for (const Node* c : v.nodes()) node(c, m, depth + 1);
  }

 private:
  const Scene& scene_;
  const FlattenOptions& opts_;
  std::vector<DrawItem>& out_;
  std::vector<const Node*> stack_;
};

}  // namespace

Mat4 transformMatrix(const Node& n) {
  return vrmlTransform(vec3(n.value("translation")), rot(n.value("rotation")), vec3(n.value("scale")),
                       rot(n.value("scaleOrientation")), vec3(n.value("center")));
}

std::vector<DrawItem> flattenScene(const Scene& scene, const FlattenOptions& opts) {
  std::vector<DrawItem> out;
  Flattener f(scene, opts, out);
  for (const Node* n : scene.root.rootNodes()) f.node(n, Mat4::identity(), 0);
  return out;
}

}  // namespace iface
