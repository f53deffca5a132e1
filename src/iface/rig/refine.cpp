#include "iface/rig/refine.h"

#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

#include "iface/rig/keys.h"
#include "iface/scene/field_values.h"

namespace iface {

namespace {

// One IndexedFaceSet's faces as written: corner points, and each corner's position in coordIndex
// (per-vertex colour and texture indices follow coordIndex positions, clause 6.23).
struct Faces {
  std::vector<std::int32_t> corners;
  std::vector<std::uint32_t> start{0};
  std::vector<std::uint32_t> position;
};

Faces facesOf(const std::vector<std::int32_t>& ci) {
  Faces f;
  std::size_t begin = 0;
  for (std::size_t i = 0; i <= ci.size(); ++i) {
    if (i < ci.size() && ci[i] >= 0) {
      f.corners.push_back(ci[i]);
      f.position.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    if (f.corners.size() - begin >= 3) {
      f.start.push_back(static_cast<std::uint32_t>(f.corners.size()));
    } else {
      f.corners.resize(begin);
      f.position.resize(begin);
    }
    begin = f.corners.size();
  }
  return f;
}

// The refinement of one face set, worked out on the canonical face and applied to every pose.
struct Plan {
  std::size_t ifs_index = 0;  // among the scene's IndexedFaceSets in document order
  Faces faces;
  Subdivision sub;
};

std::vector<Node*> faceSets(const Scene& s) {
  std::vector<Node*> out;
  forEachNode(s.root, false, [&](Node* n) {
    if (n->type && n->type->builtin && n->type->name == "IndexedFaceSet") out.push_back(n);
  });
  return out;
}

// A linearly interpolated per-corner attribute (colours: 3 floats, texture coordinates: 2): the
// refined corners' values as a new list plus an index per corner. Values are shared between
// corners with the same recipe (root face, corner weights), which depends only on the topology,
// so every pose of the face gets lists of the same length.
struct Blended {
  std::vector<float> values;
  std::vector<std::int32_t> index;  // with -1 after each face, as coordIndex
};

Blended blend(const SubdividedTopology& t, const Faces& faces, const std::vector<float>& values, std::size_t width,
              const std::vector<std::int32_t>& index_field) {
  Blended out;
  std::map<std::vector<std::uint32_t>, std::int32_t> made;  // recipe -> output index
  const std::size_t count = values.size() / width;
  std::vector<std::uint32_t> recipe;
  for (std::size_t f = 0; f + 1 < t.start.size(); ++f) {
    const std::uint32_t root = t.root[f];
    const std::uint32_t root_begin = faces.start[root], root_n = faces.start[root + 1] - root_begin;
    for (std::uint32_t c = t.start[f]; c < t.start[f + 1]; ++c) {
      recipe.assign(1, root);
      const float* w = t.weights.data() + t.weight_start[c];
      for (std::uint32_t k = 0; k < root_n; ++k) {
        std::uint32_t bits;
        std::memcpy(&bits, &w[k], sizeof bits);
        recipe.push_back(bits);
      }
      auto [it, fresh] = made.try_emplace(recipe, static_cast<std::int32_t>(out.values.size() / width));
      if (fresh) {
        std::vector<float> v(width, 0.0f);
        for (std::uint32_t k = 0; k < root_n; ++k) {
          if (w[k] == 0.0f) continue;
          const std::uint32_t pos = faces.position[root_begin + k];
          std::int64_t idx = index_field.empty() ? faces.corners[root_begin + k]
                                                 : (pos < index_field.size() ? index_field[pos] : -1);
          if (idx < 0 || static_cast<std::size_t>(idx) >= count) continue;  // as buildIndexedFaceSet: no value
          for (std::size_t a = 0; a < width; ++a) v[a] += w[k] * values[static_cast<std::size_t>(idx) * width + a];
        }
        out.values.insert(out.values.end(), v.begin(), v.end());
      }
      out.index.push_back(it->second);
    }
    out.index.push_back(-1);
  }
  return out;
}

// Writes the refinement into one pose's face set.
void rewrite(Node* ifs, const Plan& plan, DiagnosticSink* warn_sink, const std::string& name) {
  Node* coord = ifs->child("coord");
  const SubdividedTopology& t = plan.sub.topology();
  std::vector<Vec3> points = vec3sOf(coord->value("point"));
  std::vector<Vec3> refined = plan.sub.apply(points);
  std::vector<float> flat;
  flat.reserve(refined.size() * 3);
  for (const Vec3& p : refined) flat.insert(flat.end(), {p.x, p.y, p.z});
  coord->set("point", FieldValue::ofFloats(FieldType::MFVec3f, std::move(flat)));
  std::vector<std::int32_t> ci;
  ci.reserve(t.corners.size() + t.start.size());
  for (std::size_t f = 0; f + 1 < t.start.size(); ++f) {
    ci.insert(ci.end(), t.corners.begin() + t.start[f], t.corners.begin() + t.start[f + 1]);
    ci.push_back(-1);
  }
  ifs->set("coordIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(ci)));

  if (Node* color = ifs->child("color")) {
    const auto& cix = ifs->value("colorIndex").ints();
    if (!ifs->value("colorPerVertex").asBool()) {
      // One colour per face: each refined face keeps its original face's colour.
      std::vector<std::int32_t> idx;
      for (std::uint32_t r : t.root) idx.push_back(cix.empty() ? static_cast<std::int32_t>(r) : (r < cix.size() ? cix[r] : -1));
      ifs->set("colorIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(idx)));
    } else {
      Blended b = blend(t, plan.faces, color->value("color").floats(), 3, cix);
      color->set("color", FieldValue::ofFloats(FieldType::MFColor, std::move(b.values)));
      ifs->set("colorIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(b.index)));
    }
  }
  if (Node* tc = ifs->child("texCoord")) {
    Blended b = blend(t, plan.faces, tc->value("point").floats(), 2, ifs->value("texCoordIndex").ints());
    tc->set("point", FieldValue::ofFloats(FieldType::MFVec2f, std::move(b.values)));
    ifs->set("texCoordIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(b.index)));
  }
  if (ifs->child("normal")) {
    if (warn_sink)
      warn_sink->warning(ifs->loc, "IndexedFaceSet '" + name +
                                       "': its explicit Normal node is not carried through the subdivision; viewers "
                                       "compute the normals of the refined faces (creaseAngle " +
                                       std::to_string(ifs->value("creaseAngle").asFloat()) + ")");
    ifs->set("normal", FieldValue::ofNodes(FieldType::SFNode, {nullptr}));
    ifs->set("normalIndex", FieldValue::ofInts(FieldType::MFInt32, {}));
  }
}

}  // namespace

std::unique_ptr<FaceRig> refineRig(const FaceRig& rig, const RefineOptions& opts, DiagnosticSink& sink,
                                   RefineReport* report) {
  const std::size_t ne = rig.expressions().size();
  std::vector<float> weights(ne, 0.0f);
  std::unique_ptr<Scene> canon = rig.poseScene(weights);
  std::vector<std::unique_ptr<Scene>> exprs;
  for (std::size_t e = 0; e < ne; ++e) {
    weights.assign(ne, 0.0f);
    weights[e] = 1.0f;
    exprs.push_back(rig.poseScene(weights));
  }
  NodeKeys keys = computeNodeKeys(*canon);
  auto nameOf = [&](const Node* n) {
    auto it = keys.key_of.find(n);
    return it != keys.key_of.end() ? it->second : std::string("IndexedFaceSet");
  };

  std::vector<Node*> sets = faceSets(*canon);
  // A Coordinate (or Color, TextureCoordinate) shared by two face sets cannot take two
  // refinements.
  std::unordered_map<const Node*, int> uses;
  for (Node* s : sets)
    for (const char* f : {"coord", "color", "texCoord"})
      if (const Node* c = s->child(f)) ++uses[c];
  // Bounded output: each step multiplies the faces by about 4 (Loop: 4 per triangle; Catmull-
  // Clark: one quad per corner), and every expression is refined at the full size. Unit: faces.
  constexpr double kMaxRefinedFaces = 4e6;
  double predicted = 0;
  for (Node* ifs : sets) {
    double corners = 0;
    for (std::int32_t i : ifs->value("coordIndex").ints()) corners += i >= 0 ? 1 : 0;
    predicted += corners * std::pow(4.0, opts.levels);  // at least the faces Loop or Catmull-Clark make
  }
  if (predicted / 3 > kMaxRefinedFaces) {
    sink.error({}, "refine: " + std::to_string(opts.levels) + " step(s) would make about " +
                       std::to_string(static_cast<long long>(predicted / 3)) + " faces (the limit is " +
                       std::to_string(static_cast<long long>(kMaxRefinedFaces)) + "); use fewer steps");
    return nullptr;
  }
  std::vector<Plan> plans;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    Node* ifs = sets[i];
    const Node* coord = ifs->child("coord");
    if (!coord) continue;
    const std::string name = nameOf(ifs);
    bool shared = false;
    for (const char* f : {"coord", "color", "texCoord"})
      if (const Node* c = ifs->child(f); c && uses[c] > 1) shared = true;
    if (shared) {
      sink.warning(ifs->loc, "IndexedFaceSet '" + name +
                                 "' shares its Coordinate, Color or TextureCoordinate node with another face set; it is "
                                 "not refined");
      if (report) ++report->meshes_kept;
      continue;
    }
    Plan plan;
    plan.ifs_index = i;
    plan.faces = facesOf(ifs->value("coordIndex").ints());
    std::vector<Vec3> points = vec3sOf(coord->value("point"));
    Result<void> built = plan.faces.start.size() < 2
                             ? Result<void>::failure("it has no faces")
                             : plan.sub.build(plan.faces.corners, plan.faces.start, points, ifs->value("convex").asBool(),
                                              opts.scheme, opts.levels);
    if (!built) {
      const std::string& why = built.error();
      sink.warning(ifs->loc, "IndexedFaceSet '" + name + "' cannot be subdivided: " + why + "; it is kept as it is");
      if (report) ++report->meshes_kept;
      continue;
    }
    if (report) {
      ++report->meshes_refined;
      report->points_before += points.size();
      report->points_after += plan.sub.topology().point_count;
      report->faces_before += plan.faces.start.size() - 1;
      report->faces_after += plan.sub.topology().start.size() - 1;
    }
    plans.push_back(std::move(plan));
  }

  for (const Plan& p : plans) rewrite(sets[p.ifs_index], p, &sink, nameOf(sets[p.ifs_index]));
  std::vector<const Scene*> expr_ptrs;
  for (auto& s : exprs) {
    std::vector<Node*> es = faceSets(*s);
    if (es.size() != sets.size()) {
      sink.error({}, "refine: an expression's face has a different number of IndexedFaceSets from the canonical face");
      return nullptr;
    }
    for (const Plan& p : plans) rewrite(es[p.ifs_index], p, nullptr, {});
    expr_ptrs.push_back(s.get());
  }
  ExtractOptions eo;
  eo.tolerance = rig.tolerance();
  eo.check_topology = false;  // the refined faces have the connectivity the source was checked for
  return FaceRig::extract(*canon, rig.expressionNames(), expr_ptrs, eo, sink);
}

}  // namespace iface
