#include "iface/geom/flatten.h"
#include "iface/scene/field_values.h"

#include <algorithm>

namespace iface {

namespace {

class Walker {
 public:
  Walker(const Scene& s, const FlattenOptions& o, const SceneVisitor& visit) : scene_(s), opts_(o), visit_(visit) {}

  void node(const Node* n, const Mat4& m, int depth) {
    if (!n || depth > 1024 || stopped_) return;
    if (++visits_ > opts_.max_expanded_nodes) {
      stopped_ = true;
      return;
    }
    if (std::find(stack_.begin(), stack_.end(), n) != stack_.end()) return;  // defensive: no cycles
    const std::string& t = n->type->name;
    if (!n->type->builtin) return;  // an unexpanded PROTO instance: nothing known to draw
    const bool groups = t == "Transform" || t == "Group" || t == "Anchor" || t == "Billboard" || t == "Collision" ||
                        t == "Switch" || t == "LOD" || t == "Inline";
    if (!groups) {
      visit_(*n, m, stack_);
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
  bool stopped() const { return stopped_; }

 private:
  const Scene& scene_;
  const FlattenOptions& opts_;
  const SceneVisitor& visit_;
  std::vector<const Node*> stack_;
  std::size_t visits_ = 0;
  bool stopped_ = false;
};

}  // namespace

Mat4 transformMatrix(const Node& n) {
  return vrmlTransform(vec3Of(n.value("translation")), rotationOf(n.value("rotation")), vec3Of(n.value("scale")),
                       rotationOf(n.value("scaleOrientation")), vec3Of(n.value("center")));
}

bool walkScene(const Scene& scene, const FlattenOptions& opts, const SceneVisitor& visit) {
  Walker w(scene, opts, visit);
  for (const Node* n : scene.root.rootNodes()) w.node(n, Mat4::identity(), 0);
  return !w.stopped();
}

std::vector<DrawItem> flattenScene(const Scene& scene, const FlattenOptions& opts, bool* complete) {
  std::vector<DrawItem> out;
  bool done = walkScene(scene, opts, [&](const Node& n, const Mat4& world, const std::vector<const Node*>& ancestors) {
    if (n.type->name != "Shape") return;
    out.push_back({&n, n.child("geometry"), world, ancestors});
  });
  if (complete) *complete = done;
  return out;
}

}  // namespace iface
