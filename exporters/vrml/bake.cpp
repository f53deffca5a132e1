#include "exporters/vrml/bake.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>
#include <set>

#include "iface/bake/reduce.h"
#include "iface/base/text.h"
#include "iface/geom/mesh.h"
#include "iface/geom/topology.h"
#include "iface/rig/keys.h"
#include "iface/rig/normals.h"

namespace iface {

namespace {

// The edge of the ProximitySensor box that starts a looping bake at load. Unit: scene units.
constexpr float kWorldSize = 1e9f;

// NormalInterpolator between two keys (clause 6.31: along the surface of the unit sphere): the
// great-circle arc from a to b at the fraction u of its angle.
Vec3 slerpNormal(Vec3 a, Vec3 b, float u) {
  a = normalize(a);
  b = normalize(b);
  const double d = std::clamp(static_cast<double>(dot(a, b)), -1.0, 1.0);
  const double th = std::acos(d);
  if (th < 1e-6) return a + (b - a) * u;
  const double wa = std::sin((1 - u) * th) / std::sin(th), wb = std::sin(u * th) / std::sin(th);
  return a * static_cast<float>(wa) + b * static_cast<float>(wb);
}

class VrmlBaker {
 public:
  VrmlBaker(const FaceRig& rig, const BakedAnimation& b, const VrmlBakeOptions& o, VrmlBakeReport* r, DiagnosticSink& s)
      : rig_(rig), baked_(b), o_(o), report_(r), sink_(s) {}

  std::unique_ptr<Scene> run() {
    const std::size_t ne = rig_.expressions().size();
    bool points_missing = false;
    for (const BakedMorph& m : baked_.morphs) points_missing = points_missing || (!m.moved.empty() && m.points.keys.empty());
    if (baked_.expressions != ne || (!o_.compact && points_missing)) {
      sink_.error({}, "bake: the baked animation was not made from this rig for this form");
      return nullptr;
    }
    scene_ = rig_.poseScene(std::vector<float>(ne, 0.0f));  // a copy of the canonical face
    keys_ = computeNodeKeys(*scene_);
    for (const auto& [k, n] : keys_.ordered)
      if (!n->def_name.empty()) names_.insert(n->def_name);
    frames_ = baked_.frames;
    fractions_.resize(frames_);
    for (std::size_t f = 0; f < frames_; ++f) fractions_[f] = frames_ > 1 ? static_cast<float>(f) / static_cast<float>(frames_ - 1) : 0;
    if (report_) {
      report_->frames = frames_;
      report_->tolerance = baked_.positionTolerance();
    }
    clock_ = node("TimeSensor", "IFACE_Clock");
    clock_->set("cycleInterval", FieldValue::ofDoubles(FieldType::SFTime, {baked_.duration}));
    clock_->set("loop", FieldValue::ofBool(o_.loop));
    addRoot(clock_);
    if (o_.loop) addLoadStart();
    else addTouchStart();
    setPrecision();
    if (o_.compact) compactMeshes();
    else meshes();
    rigid();
    fields();
    colors();
    return std::move(scene_);
  }

 private:
  Node* node(const char* type, const std::string& def = "") {
    Node* n = scene_->newNode(builtinNodeType(type));
    if (!def.empty()) n->def_name = uniqueName(def);
    return n;
  }

  std::string uniqueName(const std::string& base) {
    std::string name = base;
    for (int i = 2; names_.count(name); ++i) name = base + "_" + std::to_string(i);
    names_.insert(name);
    return name;
  }

  // Sanitised DEF name from a key ("Head.children[1]" -> "Head_children_1").
  std::string nameFor(const std::string& key) {
    std::string s;
    for (char c : key) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
    while (!s.empty() && s.back() == '_') s.pop_back();
    return s.empty() ? "node" : s;
  }

  // The node receiving events needs a DEF name for its ROUTE.
  const std::string& defOf(Node* n) {
    if (n->def_name.empty()) n->def_name = uniqueName("IFACE_" + nameFor(keys_.key_of.at(n)));
    return n->def_name;
  }

  void addRoot(Node* n) { scene_->root.statements.push_back({Statement::Kind::kNode, n, nullptr, nullptr}); }

  void route(Node* from, const char* out, Node* to, const std::string& in) {
    Route* r = scene_->newRoute();
    r->from_node = defOf(from);
    r->from_event = out;
    r->to_node = defOf(to);
    r->to_event = in;
    r->from = from;
    r->to = to;
    scene_->root.statements.push_back({Statement::Kind::kRoute, nullptr, nullptr, r});
  }

  // Looping from load, at the start of the clip. Time 0 is 1970 (clause 4.11), so a looping
  // TimeSensor with startTime 0 is already running at load at a phase set by the wall clock, and it
  // ignores set_startTime while active (clause 6.50). So the clock is kept inactive at load
  // (stopTime 1 > startTime 0, both long past) and started by the enterTime of a ProximitySensor
  // enclosing the world: clause 6.38 makes such a sensor send enterTime when the world is loaded
  // with the viewer inside, "used to start up animations ... as soon as a world is loaded". The
  // new startTime is after stopTime, so stopTime is ignored from then on and the clock loops.
  void addLoadStart() {
    clock_->set("stopTime", FieldValue::ofDoubles(FieldType::SFTime, {1}));  // Unit: seconds since 1970.
    Node* start = node("ProximitySensor", "IFACE_Start");
    // Unit: scene units; 1e9 in every direction encloses any place a viewer can be.
    start->set("size", FieldValue::ofFloats(FieldType::SFVec3f, {kWorldSize, kWorldSize, kWorldSize}));
    addRoot(start);
    route(start, "enterTime", clock_, "set_startTime");
  }

  // Without looping, clicking the face (re)starts the animation (clause 6.51 TouchSensor
  // touchTime to TimeSensor startTime); a TouchSensor senses the geometry of its group.
  void addTouchStart() {
    Node* touch = node("TouchSensor", "IFACE_Touch");
    touch->set("description", FieldValue::ofStrings(FieldType::SFString, {"play the animation"}));
    Node* group = nullptr;
    for (const Statement& st : scene_->root.statements)
      if (st.kind == Statement::Kind::kNode && st.node->type->builtin &&
          (st.node->type->name == "Transform" || st.node->type->name == "Group")) {
        group = st.node;
        break;
      }
    if (group) {
      FieldValue kids = group->value("children");
      kids.nodes().push_back(touch);
      group->set("children", kids);
    } else {
      addRoot(touch);
    }
    route(touch, "touchTime", clock_, "set_startTime");
  }

  Node* interpolator(const char* type, const std::string& name, const BakedTrack& track) {
    return interpolator(type, name, track.keys, track.keyValues());
  }

  Node* interpolator(const char* type, const std::string& name, const std::vector<std::size_t>& kept,
                     const std::vector<float>& values) {
    return interpolator(type, name, kept, values, fractions_, clock_, "fraction_changed");
  }

  // An interpolator of the mesh being written, keyed at its frames' places along its pace and
  // driven by the pace's ScalarInterpolator (by the clock when the bake is not paced).
  Node* pacedInterpolator(const char* type, const std::string& name, const std::vector<std::size_t>& kept,
                          const std::vector<float>& values) {
    if (!o_.pace) return interpolator(type, name, kept, values);
    Node* driver = nullptr;
    const char* event = nullptr;
    pacedDriver(driver, event);
    return interpolator(type, name, kept, values, place_fraction_, driver, event);
  }

  Node* interpolator(const char* type, const std::string& name, const std::vector<std::size_t>& kept,
                     const std::vector<float>& values, const std::vector<float>& at, Node* driver, const char* event) {
    Node* n = node(type, name);
    std::vector<float> key;
    for (std::size_t i : kept) key.push_back(at[i]);
    n->set("key", FieldValue::ofFloats(FieldType::MFFloat, key));
    FieldType vt = std::string(type) == "OrientationInterpolator" ? FieldType::MFRotation
                   : std::string(type) == "ScalarInterpolator"    ? FieldType::MFFloat
                   : std::string(type) == "ColorInterpolator"     ? FieldType::MFColor
                                                                  : FieldType::MFVec3f;
    n->set("keyValue", FieldValue::ofFloats(vt, values));
    addRoot(n);
    route(driver, event, n, "set_fraction");
    if (report_) {
      ++report_->interpolators;
      report_->keys += kept.size();
    }
    return n;
  }

  // The moving meshes: split into parts where the face set allows it (docs/vrml-bake.md,
  // "Moving parts"), else one CoordinateInterpolator for the whole mesh.
  void meshes() {
    for (const BakedMorph& morph : baked_.morphs) {
      if (morph.moved.empty()) continue;  // recoloured only (colors())
      // The grid first: its step is the rounding, which the pace's tolerance leaves room for.
      Node* ifs = nullptr;
      Node* shape = nullptr;
      Holder holder;
      const bool placed = o_.parts != VrmlBakeOptions::MeshParts::kWhole &&
                          meshShape(rig_.meshes()[morph.mesh], ifs, shape, holder);
      fine_grid_ = o_.parts == VrmlBakeOptions::MeshParts::kSplit;
      setGrid(rig_.meshes()[morph.mesh], morph, placed);
      setPace(morph);
      browser_normals_ = o_.parts == VrmlBakeOptions::MeshParts::kShared;
      if (!placed || !splitMesh(morph, ifs, shape, holder)) wholeMesh(morph, pace_.keys, placed ? &holder : nullptr, shape);
      browser_normals_ = false;
      grid_ = false;
      pos_scale_ = decimal_scale_;
    }
  }

  // ---- paced keys (docs/vrml-bake.md, "Paced keys")
  // A mesh's points move along a path through the poses of its expressions at a pace set by the
  // weight curves: a smile fading in along an ease curve goes in a straight line at a varying
  // speed. Keyed in time, each change of speed needs keys of every moving point; keyed along the
  // path, only its turns do, and one ScalarInterpolator (clock fraction -> place along the path)
  // carries the speed. The pace is made from all the mesh's moving points (reducePaced); its
  // keys are the whole mesh's keys, and each point's own keys are pace keys too where they
  // suffice (reduceOnPace), so the keys of the parts of one mesh coincide and a point shared by
  // two parts plays the same in both.
  void setPace(const BakedMorph& morph) {
    pace_node_ = nullptr;
    pace_mesh_ = morph.mesh;
    if (o_.pace) {
      pace_ = reducePaced(morph.points.values, frames_, morph.points.comps, reductionTolerance());
    } else {
      pace_.keys = reduceLinear(morph.points.values, frames_, morph.points.comps, reductionTolerance());
      pace_.place.resize(frames_);
      for (std::size_t f = 0; f < frames_; ++f) pace_.place[f] = static_cast<double>(f);
    }
    place_fraction_.resize(frames_);
    for (std::size_t f = 0; f < frames_; ++f)
      place_fraction_[f] = frames_ > 1 ? static_cast<float>(pace_.place[f] / static_cast<double>(frames_ - 1)) : 0;
  }

  // The ScalarInterpolator of the mesh's pace, made when an interpolator first needs it: from the
  // clock's fraction to the place along the path, a key wherever the place is off the line
  // between its neighbours by more than kPaceTolerance. A mesh whose places are all at their
  // times (its path never pays for a pace) is driven by the clock itself.
  static constexpr double kPaceTolerance = 1e-5;  // Unit: frames.
  void pacedDriver(Node*& driver, const char*& event) {
    if (!pace_node_) {
      std::vector<float> off(frames_);
      bool timed = true;
      for (std::size_t f = 0; f < frames_; ++f) {
        off[f] = static_cast<float>(pace_.place[f] - static_cast<double>(f));
        timed = timed && off[f] == 0;
      }
      if (timed) {
        pace_node_ = clock_;
      } else {
        const RigMesh& mesh = rig_.meshes()[pace_mesh_];
        const std::vector<std::size_t> kept = reduceLinear(off, frames_, 1, kPaceTolerance);
        std::vector<float> values;
        for (std::size_t f : kept) values.push_back(place_fraction_[f]);
        pace_node_ = interpolator("ScalarInterpolator", "IFACE_" + nameFor(mesh.key) + "_pace", kept, values);
      }
    }
    driver = pace_node_;
    event = pace_node_ == clock_ ? "fraction_changed" : "value_changed";
  }

  // Where a Shape stands: in a grouping node's MFNode field, or among the root statements.
  struct Holder {
    std::vector<Node*>* list = nullptr;  // the MFNode field's nodes; nullptr at the root
    bool found = false;
  };
  // One CoordinateInterpolator (and NormalInterpolator for explicit normals) for the whole mesh,
  // at `kept` (the pace keys).
  void wholeMesh(const BakedMorph& morph, const std::vector<std::size_t>& kept, Holder* holder = nullptr,
                 Node* shape = nullptr) {
    const RigMesh& mesh = rig_.meshes()[morph.mesh];
    const std::vector<std::uint32_t>& idx = morph.moved;
    Node* coord = keys_.by_key.at(mesh.key);
    const std::vector<float>& track = morph.points.values;
    // Key values are the whole point arrays (clause 6.14), the unmoved points included.
    std::vector<float> values;
    values.reserve(kept.size() * mesh.points.size() * 3);
    std::vector<Vec3> pts = mesh.points;
    for (std::size_t f : kept) {
      const float* row = track.data() + f * idx.size() * 3;
      for (std::size_t k = 0; k < idx.size(); ++k) pts[idx[k]] = Vec3(row[3 * k], row[3 * k + 1], row[3 * k + 2]);
      for (const Vec3& p : pts) values.insert(values.end(), {roundPos(p.x), roundPos(p.y), roundPos(p.z)});
      explicitNormals(coord, pts);
    }
    if (grid_ && holder && shape) {
      std::vector<float> still;
      still.reserve(mesh.points.size() * 3);
      for (const Vec3& p : mesh.points) still.insert(still.end(), {roundPos(p.x), roundPos(p.y), roundPos(p.z)});
      toGrid(still);
      coord->set("point", FieldValue::ofFloats(FieldType::MFVec3f, still));
      toGrid(values);
      wrapInGrid(*holder, shape, mesh);
    }
    Node* ci = pacedInterpolator("CoordinateInterpolator", "IFACE_" + nameFor(mesh.key) + "_anim", kept, values);
    route(ci, "value_changed", coord, "set_point");
    // Explicit normals follow the points (recomputed from them at each key).
    for (auto& [ifs, nv] : normal_tracks_) {
      Node* normal = ifs->child("normal");
      Node* ni = pacedInterpolator("NormalInterpolator", "IFACE_" + nameFor(keys_.key_of.at(normal)) + "_anim", kept, nv);
      route(ni, "value_changed", normal, "set_vector");
    }
    if (report_) {
      VrmlBakeReport::Part rp;
      rp.mesh = mesh.key;
      rp.points = mesh.points.size();
      rp.keys = kept.size();
      rp.normal_keys = normal_tracks_.empty() ? 0 : kept.size();
      rp.whole = true;
      report_->parts.push_back(rp);
    }
    normal_tracks_.clear();
  }

  // The keys of one point's or normal's track (3 values a frame) of the mesh being written: on its
  // pace, else by halving the frames (docs/vrml-bake.md, "Moving parts").
  std::vector<std::size_t> ownKeys(const std::vector<float>& track, double tolerance) const {
    return o_.pace ? reduceOnPace(track, frames_, 3, tolerance, pace_) : reduceBisect(track, frames_, 3, tolerance);
  }

  // The index j of the kept frames `ks` (at least two) such that frame f lies between ks[j - 1]
  // and ks[j] (the first or last span beyond the ends).
  static std::size_t spanOf(const std::vector<std::size_t>& ks, std::size_t f) {
    std::size_t j = static_cast<std::size_t>(std::upper_bound(ks.begin(), ks.end(), f) - ks.begin());
    if (j == 0) j = 1;
    if (j >= ks.size()) j = ks.size() - 1;
    return j;
  }

  // Where frame f stands between kept frames a and b of the mesh being written, as the
  // interpolators played at its pace see it: the fraction of the way from a's place to b's.
  double along(std::size_t a, std::size_t b, std::size_t f) const {
    const double span = pace_.place[b] - pace_.place[a];
    return span > 0 ? (pace_.place[f] - pace_.place[a]) / span : 0;
  }

  // ---- printing to the tolerance's precision
  // Points are written rounded to `decimals_` places: the fewest places whose rounding error, half
  // a unit of the last place, is at most kRoundingShare of the position tolerance. The keys are
  // chosen within the rest of the tolerance (reductionTolerance), so reduction and rounding
  // together stay within it (see splitMesh for the two roundings a point goes through).
  static constexpr double kRoundingShare = 0.1;  // Unit: fraction of the position tolerance.
  // Normals: 3 places, at most 0.0005 off per component (0.03 degrees; a unit vector's length
  // within 0.001 of 1). Unit: decimal places.
  static constexpr int kNormalDecimals = 3;
  static constexpr double kNormalScale = 1000;  // 10^kNormalDecimals
  static_assert(kNormalDecimals == 3, "kNormalScale is 10^kNormalDecimals");
  // How far a written normal may stray from the crease normal of the played points at any frame
  // (each component of the unit vector; 0.01 is about 0.6 degrees). Unit: unit-vector component.
  static constexpr double kNormalTolerance = 0.01;
  void setPrecision() {
    const double tol = baked_.positionTolerance();
    decimals_ = 0;
    while (decimals_ < 9 && 0.5 * std::pow(10.0, -decimals_) > kRoundingShare * tol) ++decimals_;
    pos_scale_ = decimal_scale_ = std::pow(10.0, decimals_);
  }
  double roundingError() const { return 0.5 / pos_scale_; }  // Unit: scene units.
  // Each point is rounded twice at most (its own keys, then its values at other keys of its part).
  double reductionTolerance() const { return std::max(0.0, baked_.positionTolerance() - 2 * roundingError()); }
  float roundPos(float v) const { return static_cast<float>(std::nearbyint(static_cast<double>(v) * pos_scale_) / pos_scale_); }
  static float roundNormal(float v) {
    constexpr double s = kNormalScale;
    return static_cast<float>(std::nearbyint(static_cast<double>(v) * s) / s);
  }

  // ---- the grid: a split or whole-interpolated mesh's points written as whole numbers of a step
  // from a centre on that grid, under a Transform of that scale and translation (clause 6.52: the
  // Shape's points are in its coordinate system), so that a number has no point and no leading
  // zero. The step is a rounding whose error, half a step, is kRoundingShare of the position
  // tolerance (the decimal form's bound, which its powers of ten mostly undercut: 0.000005 of
  // 0.000035 for the sample head), so a number is also a digit shorter than the decimals. Every
  // part of a mesh shares the one Transform, so the copies of a seam point are the same integers.
  // Whole numbers of steps up to 2^24 are exact in a float; a mesh too large for that stays
  // decimal, as does one whose numbers are shorter so ("1 0 0"). Set before the mesh's pace,
  // whose tolerance leaves room for the rounding; `placed`: the mesh's Shape can be wrapped.
  static constexpr double kGridLimit = 16777216;  // 2^24. Unit: grid steps.
  void setGrid(const RigMesh& mesh, const BakedMorph& morph, bool placed) {
    grid_ = false;
    pos_scale_ = decimal_scale_;
    if (!o_.grid || !placed || mesh.points.empty()) return;
    // The split by keys writes its moving seam points twice, each rounded twice, and the two
    // copies differ by up to two roundings: there the finer step of the decimals (fine_grid_).
    const double scale = fine_grid_ ? decimal_scale_ : 1 / (2 * kRoundingShare * baked_.positionTolerance());  // Unit: steps per scene unit.
    if (!std::isfinite(scale)) return;
    Vec3 lo = mesh.points[0], hi = lo;
    for (const Vec3& p : mesh.points) {
      lo = Vec3(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
      hi = Vec3(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
    }
    const double l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
    for (int c = 0; c < 3; ++c) {
      grid_origin_[c] = std::nearbyint(0.5 * (l[c] + h[c]) * scale);
      // The points' steps from the centre, with room for the motion (the rig's offsets are far
      // smaller than the mesh; the float limit is what matters).
      if (!std::isfinite(grid_origin_[c]) || (h[c] - l[c]) * scale >= kGridLimit / 2) return;
    }
    // Only where it is shorter: measured on the still points and the moving points at 64 frames
    // spread over the timeline, as each form would write them.
    double decimal = 0, on_grid = 0;
    auto count = [&](float v, int c) {
      std::string a, b;
      appendFloatPacked(a, static_cast<float>(std::nearbyint(static_cast<double>(v) * decimal_scale_) / decimal_scale_));
      appendFloatPacked(b, static_cast<float>(std::nearbyint(static_cast<double>(v) * scale) - grid_origin_[c]));
      decimal += static_cast<double>(a.size());
      on_grid += static_cast<double>(b.size());
    };
    for (const Vec3& p : mesh.points) {
      count(p.x, 0);
      count(p.y, 1);
      count(p.z, 2);
    }
    const std::size_t comps = morph.points.comps, stride = std::max<std::size_t>(1, frames_ / 64);
    for (std::size_t f = 0; f < frames_; f += stride)
      for (std::size_t i = 0; i < comps; ++i) count(morph.points.values[f * comps + i], static_cast<int>(i % 3));
    if (on_grid >= decimal) return;
    grid_ = true;
    pos_scale_ = scale;
  }
  // A position rounded by roundPos, as written: its grid steps from the centre (on the grid),
  // else itself. `c` is the coordinate (0 x, 1 y, 2 z).
  float gridded(float v, int c) const {
    return grid_ ? static_cast<float>(std::nearbyint(static_cast<double>(v) * pos_scale_) - grid_origin_[c]) : v;
  }
  void toGrid(std::vector<float>& xyz) const {
    if (!grid_) return;
    for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = gridded(xyz[i], static_cast<int>(i % 3));
  }
  // Puts the mesh's Shape under the Transform of its grid, where the Shape stood; the parts then
  // go beside it there.
  void wrapInGrid(Holder& holder, Node* shape, const RigMesh& mesh) {
    if (!grid_) return;
    Node* t = node("Transform", "IFACE_" + nameFor(mesh.key) + "_grid");
    const auto step = static_cast<float>(1 / pos_scale_);
    t->set("translation", FieldValue::ofFloats(FieldType::SFVec3f,
                                               {static_cast<float>(grid_origin_[0] / pos_scale_), static_cast<float>(grid_origin_[1] / pos_scale_),
                                                static_cast<float>(grid_origin_[2] / pos_scale_)}));
    t->set("scale", FieldValue::ofFloats(FieldType::SFVec3f, {step, step, step}));
    t->set("children", FieldValue::ofNodes(FieldType::MFNode, {shape}));
    if (holder.list) {
      std::replace(holder.list->begin(), holder.list->end(), shape, t);
    } else {
      for (Statement& st : scene_->root.statements)
        if (st.kind == Statement::Kind::kNode && st.node == shape) st.node = t;
    }
    holder.list = &t->entry(static_cast<std::uint32_t>(t->findField("children")))->value.nodes();
  }

  // ---- the split into parts

  // The one place that holds `n`; found is false when it is held twice (USE) or only in an
  // SFNode field.
  Holder holderOf(const Node* n) {
    Holder h;
    int count = 0;
    bool at_root = false;
    for (const Statement& st : scene_->root.statements)
      if (st.kind == Statement::Kind::kNode && st.node == n) {
        ++count;
        at_root = true;
      }
    for (const auto& kv : keys_.ordered)
      for (FieldEntry& e : kv.second->entries) {
        if (!e.is_ref.empty() || e.value.storage() != Storage::kNode) continue;
        for (Node* c : e.value.nodes())
          if (c == n) {
            ++count;
            if (e.value.type() == FieldType::MFNode) h.list = &e.value.nodes();
          }
      }
    h.found = count == 1 && (at_root || h.list);
    return h;
  }

  // Puts `s` right after the Shape `after` (and after the parts already put there).
  void insertAfter(Holder& h, const Node* after, std::size_t& placed, Node* s) {
    if (h.list) {
      auto pos = std::find(h.list->begin(), h.list->end(), after) - h.list->begin();
      h.list->insert(h.list->begin() + pos + 1 + static_cast<std::ptrdiff_t>(placed++), s);
      return;
    }
    auto& sts = scene_->root.statements;
    auto pos = std::find_if(sts.begin(), sts.end(), [&](const Statement& st) { return st.kind == Statement::Kind::kNode && st.node == after; });
    sts.insert(pos + 1 + static_cast<std::ptrdiff_t>(placed++), {Statement::Kind::kNode, s, nullptr, nullptr});
  }

  // How many times `n` is referenced from node fields (USE'd nodes count once per use).
  int referenceCount(const Node* n) {
    int count = 0;
    for (const Statement& st : scene_->root.statements)
      if (st.kind == Statement::Kind::kNode && st.node == n) ++count;
    for (const auto& kv : keys_.ordered)
      for (const FieldEntry& e : kv.second->entries)
        if (e.is_ref.empty() && e.value.storage() == Storage::kNode)
          for (Node* c : e.value.nodes()) count += c == n;
    return count;
  }

  // 3b's rule, for points and normals alike (docs/vrml-bake.md, "Moving parts"): in each part,
  // the tracks only it holds are reduced together on the pace, keeping the keys of the tracks it
  // shares with another part (each of those follows its own keys in both), and take the part's
  // keys and their sampled values (rounded by `round`) as their own, where those are fewer than
  // the union of their own keys. `members[p]`: the members (points or normal groups) of part p,
  // in any order and repeated; `slot[m]`: member m's track, or -1 when it never changes;
  // `track(k, f, c)`: component c of track k at frame f.
  template <class Track, class Round>
  void keyPartsTogether(std::vector<std::vector<std::size_t>>& members, const std::vector<int>& slot,
                        std::vector<std::vector<std::size_t>>& own, std::vector<std::vector<float>>& own_values,
                        double tolerance, const Track& track, const Round& round) const {
    if (!o_.pace) return;
    std::vector<int> holders(slot.size(), 0);
    for (std::vector<std::size_t>& pm : members) {
      std::sort(pm.begin(), pm.end());
      pm.erase(std::unique(pm.begin(), pm.end()), pm.end());
      for (std::size_t m : pm) ++holders[m];
    }
    for (const std::vector<std::size_t>& pm : members) {
      std::vector<std::size_t> inner, required;
      std::set<std::size_t> all;
      for (std::size_t m : pm) {
        if (slot[m] < 0) continue;
        const std::vector<std::size_t>& ks = own[static_cast<std::size_t>(slot[m])];
        all.insert(ks.begin(), ks.end());
        if (holders[m] == 1) inner.push_back(static_cast<std::size_t>(slot[m]));
        else required.insert(required.end(), ks.begin(), ks.end());
      }
      if (inner.size() < 2) continue;
      std::sort(required.begin(), required.end());
      required.erase(std::unique(required.begin(), required.end()), required.end());
      std::vector<float> together(frames_ * 3 * inner.size());
      for (std::size_t f = 0; f < frames_; ++f)
        for (std::size_t i = 0; i < inner.size(); ++i)
          for (int c = 0; c < 3; ++c) together[(f * inner.size() + i) * 3 + static_cast<std::size_t>(c)] = track(inner[i], f, c);
      const std::vector<std::size_t> joint = reduceOnPace(together, frames_, 3 * inner.size(), tolerance, pace_, required);
      if (joint.size() >= all.size()) continue;
      for (std::size_t k : inner) {
        own[k] = joint;
        own_values[k].clear();
        for (std::size_t f : joint)
          for (int c = 0; c < 3; ++c) own_values[k].push_back(round(track(k, f, c)));
      }
    }
  }

  // The two-part form's still normals where the still part meets the moving one: there the
  // moving part's normals are the browser's, made from its own faces only (clause 6.23), so a
  // still corner at a point the moving part shares takes the normal of the moving faces around
  // that point (area-weighted, those within the crease angle of its own face, as cornerNormals
  // does), and the shading does not step at the seam. The faces round such a point never move
  // (a face is still only when no point of a face around it moves), so neither normal changes.
  // That normal is off the point's own, made from all the faces around it, by the bend of the
  // surface there; where it is off by more than kSeamBend, the still faces at that point join the
  // moving part (their points then written at its keys), until no seam point bends more or after
  // kSeamRounds rounds: that is what this does without `normals`; with them, it takes the moving
  // faces as they are and sets the still corners at the seam. Measured on the sample skin: its
  // seam normals bend by 1.9 degrees on average, 4.6 at most (33 without the growth, where the
  // seam ran along the brows; 3 degrees as the bound made a moving part of 3,517 points instead
  // of 2,794, the demo minute 26.2 MB instead of 21.9: docs/vrml-bake.md).
  static constexpr double kSeamBend = 0.0873;  // 5 degrees. Unit: radians.
  static constexpr int kSeamRounds = 64;  // Unit: rings of faces.
  static void meetTheMovingPart(const Node& ifs, const std::vector<std::vector<std::int32_t>>& faces,
                                std::vector<bool>& face_moves, const std::vector<std::size_t>& corner_start,
                                const std::vector<Vec3>& pts, std::vector<Vec3>* normals) {
    if (!ifs.value("normalPerVertex").asBool()) return;  // one normal per face: its own alone
    const float crease = ifs.value("creaseAngle").asFloat();
    const float flip = ifs.value("ccw").asBool() ? 1.0f : -1.0f;
    std::vector<Vec3> face_normal(faces.size());  // Newell's vectors (area-weighted)
    for (std::size_t g = 0; g < faces.size(); ++g) face_normal[g] = newellVector(pts, faces[g]) * flip;
    std::vector<std::vector<std::size_t>> faces_at(pts.size());
    for (std::size_t g = 0; g < faces.size(); ++g)
      for (std::int32_t v : faces[g]) faces_at[static_cast<std::size_t>(v)].push_back(g);
    auto within = [&](std::size_t f, std::size_t g) {
      const Vec3 a = normalize(face_normal[f]), b = normalize(face_normal[g]);
      return g == f || std::acos(std::clamp(static_cast<double>(dot(a, b)), -1.0, 1.0)) < crease;
    };
    for (int round = 0; round < (normals ? 1 : kSeamRounds); ++round) {
      std::vector<std::size_t> join;
      for (std::size_t f = 0; f < faces.size(); ++f) {
        if (face_moves[f]) continue;
        for (std::size_t c = 0; c < faces[f].size(); ++c) {
          const auto v = static_cast<std::size_t>(faces[f][c]);
          Vec3 moving, all;
          for (std::size_t g : faces_at[v])
            if (within(f, g)) {
              all = all + face_normal[g];
              if (face_moves[g]) moving = moving + face_normal[g];
            }
          if (length(moving) == 0) continue;
          if (normals) {
            (*normals)[corner_start[f] + c] = normalize(moving);
          } else if (std::acos(std::clamp(static_cast<double>(dot(normalize(moving), normalize(all))), -1.0, 1.0)) > kSeamBend) {
            join.push_back(f);
            break;
          }
        }
      }
      if (join.empty()) break;
      for (std::size_t f : join) face_moves[f] = true;
    }
  }

  // The one IndexedFaceSet on the mesh's Coordinate, in the one Shape, held in one children list
  // (or among the root statements): what the split and the grid rewrite. False when not so.
  bool meshShape(const RigMesh& mesh, Node*& ifs, Node*& shape, Holder& holder) {
    const Node* coord = keys_.by_key.at(mesh.key);
    ifs = shape = nullptr;
    for (const auto& kv : keys_.ordered) {
      Node* n = kv.second;
      if (n->type->builtin && n->type->name == "IndexedFaceSet" && n->child("coord") == coord) {
        if (ifs) return false;
        ifs = n;
      }
    }
    if (!ifs || referenceCount(coord) != 1 || referenceCount(ifs) != 1) return false;
    for (const auto& kv : keys_.ordered)
      if (kv.second->type->builtin && kv.second->type->name == "Shape" && kv.second->child("geometry") == ifs) shape = kv.second;
    if (!shape) return false;
    holder = holderOf(shape);
    return holder.found;
  }

  // Splits a moving mesh into parts (docs/vrml-bake.md, "Moving parts"), or interpolates it whole
  // where that is smaller. `ifs`, `shape`, `holder`: its face set, Shape and the Shape's place, as
  // meshShape found them. False when its face set is not one this split handles (then the whole
  // mesh is interpolated by the caller).
  bool splitMesh(const BakedMorph& morph, Node* ifs, Node* shape, Holder holder) {
    const RigMesh& mesh = rig_.meshes()[morph.mesh];
    Node* coord = keys_.by_key.at(mesh.key);
    // What the split carries over: per-vertex colours indexed by coordIndex, texture coordinates
    // indexed by coordIndex or by a texCoordIndex of their own (clause 6.23: the same faces, one
    // index per corner; a FaceGen head's seams); the normals are made here. Other indexings keep
    // the whole mesh.
    Node* color = ifs->child("color");
    Node* tex = ifs->child("texCoord");
    if (ifs->child("normal") || !ifs->value("colorIndex").ints().empty() || !ifs->value("normalIndex").ints().empty() ||
        (color && !ifs->value("colorPerVertex").asBool()))
      return false;
    const bool tex_indexed = !ifs->value("texCoordIndex").ints().empty();  // else by coordIndex
    if (!tex && tex_indexed) return false;
    const std::vector<std::vector<std::int32_t>> tex_faces =
        tex_indexed ? splitFaces(ifs->value("texCoordIndex").ints()) : std::vector<std::vector<std::int32_t>>{};
    const std::size_t n = mesh.points.size();
    // Copies: the first part's nodes are the mesh's own, rewritten below.
    const std::vector<float> all_colors = color ? color->value("color").floats() : std::vector<float>{};
    const std::vector<float> all_uvs = tex ? tex->value("point").floats() : std::vector<float>{};
    const std::vector<float>* colors = color ? &all_colors : nullptr;
    const std::vector<float>* uvs = tex ? &all_uvs : nullptr;
    if ((colors && colors->size() < 3 * n) || (uvs && !tex_indexed && uvs->size() < 2 * n)) return false;
    // The first part rewrites the mesh's own Color and TextureCoordinate: not when another face
    // set uses them too, or when the rig changes one of these nodes' fields (its interpolator
    // would send whole-mesh values).
    if ((color && referenceCount(color) != 1) || (tex && referenceCount(tex) != 1)) return false;
    for (const RigField& rf : rig_.fields())
      for (const Node* x : {static_cast<const Node*>(ifs), static_cast<const Node*>(coord), static_cast<const Node*>(color),
                            static_cast<const Node*>(tex)})
        if (x && keys_.key_of.count(x) && keys_.key_of.at(x) == rf.node_key) return false;
    const std::vector<std::vector<std::int32_t>> faces = splitFaces(ifs->value("coordIndex").ints());
    if (faces.empty()) return false;
    for (const auto& f : faces)
      for (std::int32_t i : f)
        if (i < 0 || static_cast<std::size_t>(i) >= n) return false;
    if (tex_indexed) {
      // The same faces corner for corner, short ones (dropped by splitFaces) included.
      auto sizes = [](const std::vector<std::int32_t>& ix) {
        std::vector<std::size_t> out{0};
        for (std::int32_t i : ix) {
          if (i < 0) out.push_back(0);
          else ++out.back();
        }
        if (out.back() == 0) out.pop_back();
        return out;
      };
      if (sizes(ifs->value("texCoordIndex").ints()) != sizes(ifs->value("coordIndex").ints())) return false;
      if (tex_faces.size() != faces.size()) return false;
      for (std::size_t fi = 0; fi < faces.size(); ++fi) {
        if (tex_faces[fi].size() != faces[fi].size()) return false;
        for (std::int32_t t : tex_faces[fi])
          if (t < 0 || 2 * static_cast<std::size_t>(t) + 1 >= all_uvs.size()) return false;
      }
    }
    if (cornerNormals(*ifs, mesh.points).empty()) return false;

    // 1. Each moving point's own keys (within the reduction tolerance) and its values there,
    // rounded: the piecewise-linear curve L_v the point follows in every part that holds it. A
    // point the rig moves but this animation never takes further from its rest than the
    // reduction tolerance (an expression not played, the faint edge of one that is) is written
    // still: at its rest, rounded, it is within the tolerance at every frame, and the faces round
    // it need not move.
    const std::size_t nm = morph.moved.size();
    std::vector<int> slot(n, -1);
    std::vector<std::vector<std::size_t>> own(nm);
    std::vector<std::vector<float>> own_values(nm);
    {
      std::vector<float> one(frames_ * 3);
      for (std::size_t k = 0; k < nm; ++k) {
        const Vec3& rest = mesh.points[morph.moved[k]];
        double far = 0;  // Unit: scene units, the largest coordinate difference.
        for (std::size_t f = 0; f < frames_; ++f)
          for (int c = 0; c < 3; ++c) {
            one[3 * f + c] = morph.points.values[f * 3 * nm + 3 * k + c];
            const float r = c == 0 ? rest.x : c == 1 ? rest.y : rest.z;
            far = std::max(far, std::fabs(static_cast<double>(one[3 * f + c]) - static_cast<double>(r)));
          }
        if (far <= reductionTolerance()) continue;
        slot[morph.moved[k]] = static_cast<int>(k);
        own[k] = ownKeys(one, reductionTolerance());
        for (std::size_t f : own[k])
          for (int c = 0; c < 3; ++c) own_values[k].push_back(roundPos(one[3 * f + c]));
      }
    }
    std::vector<Vec3> still(n);
    for (std::size_t i = 0; i < n; ++i) still[i] = Vec3(roundPos(mesh.points[i].x), roundPos(mesh.points[i].y), roundPos(mesh.points[i].z));
    // L_v at a frame.
    auto at = [&](std::uint32_t v, std::size_t f) -> Vec3 {
      if (slot[v] < 0) return still[v];
      const std::vector<std::size_t>& ks = own[static_cast<std::size_t>(slot[v])];
      const std::vector<float>& kv = own_values[static_cast<std::size_t>(slot[v])];
      const std::size_t j = spanOf(ks, f);
      const double u = along(ks[j - 1], ks[j], f);
      Vec3 r;
      float* out[3] = {&r.x, &r.y, &r.z};
      for (int c = 0; c < 3; ++c) {
        const double x0 = kv[3 * (j - 1) + c], x1 = kv[3 * j + c];
        *out[c] = static_cast<float>(x0 + (x1 - x0) * u);
      }
      return r;
    };

    // 2. Which expressions move each point (the rig's sparse offsets), and, for the normals,
    // those that move any point of a face around it.
    const std::size_t ne = rig_.expressions().size();
    std::vector<std::vector<bool>> moves(n, std::vector<bool>(ne, false));
    for (std::size_t e = 0; e < ne; ++e)
      for (const MeshDelta& md : rig_.expressions()[e].meshes)
        if (md.mesh == morph.mesh)
          for (std::uint32_t i : md.indices) moves[i][e] = slot[i] >= 0;  // moved in this animation
    std::vector<std::vector<bool>> ring = moves;
    for (const auto& f : faces) {
      std::vector<bool> u(ne, false);
      for (std::int32_t i : f)
        for (std::size_t e = 0; e < ne; ++e) u[e] = u[e] || moves[static_cast<std::size_t>(i)][e];
      for (std::int32_t i : f)
        for (std::size_t e = 0; e < ne; ++e) ring[static_cast<std::size_t>(i)][e] = ring[static_cast<std::size_t>(i)][e] || u[e];
    }
    // 3. Faces by part: whether any expression moves a point of the face or of a face around it
    // (so that a part where none does has still normals too), and the number of keys its most
    // demanding point needs, to within a factor of four on a pace, two keyed by the clock (points
    // near the edge of a moving region move little and need few keys; on a pace the keys of the
    // points are all pace keys, so larger parts share more of them). docs/vrml-bake.md gives the
    // measured alternatives.
    const double bands_per_doubling = o_.pace ? 0.5 : 1.0;  // Unit: bands per doubling of keys.
    std::map<std::pair<bool, int>, std::size_t> part_of_class;
    std::vector<std::vector<std::size_t>> part_faces;
    std::vector<bool> part_moves;
    std::vector<bool> face_moves(faces.size(), false);
    for (std::size_t fi = 0; fi < faces.size(); ++fi)
      for (std::int32_t i : faces[fi]) {
        const auto v = static_cast<std::size_t>(i);
        face_moves[fi] = face_moves[fi] || std::find(ring[v].begin(), ring[v].end(), true) != ring[v].end();
      }
    // The two-part form's moving part (the browser's normals, below): every face that moves or
    // touches one that does, and the still faces where its seam would bend the shading.
    std::vector<bool> shared_moves = face_moves;
    if (o_.parts == VrmlBakeOptions::MeshParts::kSmaller || o_.parts == VrmlBakeOptions::MeshParts::kShared)
      meetTheMovingPart(*ifs, faces, shared_moves, {}, still, nullptr);
    for (std::size_t fi = 0; fi < faces.size(); ++fi) {
      const bool any = browser_normals_ ? shared_moves[fi] : face_moves[fi];
      std::size_t most = 0;
      for (std::int32_t i : faces[fi]) {
        const auto v = static_cast<std::size_t>(i);
        if (slot[v] >= 0) most = std::max(most, own[static_cast<std::size_t>(slot[v])].size());
      }
      const int band = browser_normals_ ? (any ? 0 : -1)
                       : any && most > 0 ? static_cast<int>(std::log2(static_cast<double>(most)) * bands_per_doubling)
                                         : -1;
      auto [it, fresh] = part_of_class.try_emplace({any, band}, part_faces.size());
      if (fresh) {
        part_faces.emplace_back();
        part_moves.push_back(any);
      }
      part_faces[it->second].push_back(fi);
    }
    // 3b. Each part's point keys (on a pace). A point that only one part holds needs to play the
    // same nowhere else, so the points a part alone holds are reduced together (all their tracks
    // within the tolerance between the same keys) instead of each on its own: their own keys
    // scatter over the pace keys, and the part, keyed at all of them, writes every point at
    // their union. The keys of the points on its seams are kept (each follows its own curve in
    // both parts that hold it), and no segment reaches past one. A point alone in its part then
    // follows the part's keys at its sampled values; where the union of the points' own keys is
    // the fewer, they stay.
    {
      std::vector<std::vector<std::size_t>> part_points(part_faces.size());
      for (std::size_t p = 0; p < part_faces.size(); ++p)
        for (std::size_t fi : part_faces[p])
          for (std::int32_t i : faces[fi]) part_points[p].push_back(static_cast<std::size_t>(i));
      keyPartsTogether(part_points, slot, own, own_values, reductionTolerance(),
                       [&](std::size_t k, std::size_t f, int c) { return morph.points.values[f * 3 * nm + 3 * k + static_cast<std::size_t>(c)]; },
                       [&](float v) { return roundPos(v); });
    }

    // Corner numbering of splitFaces order (cornerNormals' order).
    std::vector<std::size_t> corner_start(faces.size() + 1, 0);
    for (std::size_t fi = 0; fi < faces.size(); ++fi) corner_start[fi + 1] = corner_start[fi] + faces[fi].size();
    const std::size_t corners = corner_start.back();
    std::vector<std::uint32_t> corner_point(corners);
    for (std::size_t fi = 0; fi < faces.size(); ++fi)
      for (std::size_t c = 0; c < faces[fi].size(); ++c) corner_point[corner_start[fi] + c] = static_cast<std::uint32_t>(faces[fi][c]);

    // 4. The normals: clause 6.23's crease normals of the whole mesh at the played points L_v
    // (so both sides of a seam get the same vector). Corners of one point whose written normals
    // agree at every frame share one normal (one smoothing group); each normal that changes gets,
    // like a point, its own keys within the normal tolerance and follows that curve (the arc
    // between its keys, clause 6.31) in its part.
    std::vector<Vec3> pose(n);
    auto meshNormals = [&](std::size_t f) {
      for (std::uint32_t v = 0; v < n; ++v) pose[v] = at(v, f);
      return cornerNormals(*ifs, pose);
    };
    auto rounded = [](const Vec3& v) { return Vec3(roundNormal(v.x), roundNormal(v.y), roundNormal(v.z)); };
    std::vector<Vec3> still_normals = cornerNormals(*ifs, still);
    if (browser_normals_) meetTheMovingPart(*ifs, faces, shared_moves, corner_start, still, &still_normals);
    std::vector<std::uint64_t> sig(corners, 1469598103934665603ull);
    std::vector<bool> changes(corners, false);
    auto mix = [&](std::size_t c, const Vec3& nv) {
      for (float x : {nv.x, nv.y, nv.z}) {
        const auto q = static_cast<std::int32_t>(std::lround(static_cast<double>(x) * kNormalScale));
        sig[c] = (sig[c] ^ static_cast<std::uint32_t>(q)) * 1099511628211ull;
      }
    };
    const bool any_moves = std::find(part_moves.begin(), part_moves.end(), true) != part_moves.end();
    // With the browser's normals only the still part has normals of its own, and they never
    // change: corners share a normal where the written vectors agree.
    if (browser_normals_)
      for (std::size_t c = 0; c < corners; ++c) mix(c, rounded(still_normals[c]));
    for (std::size_t f = 0; any_moves && !browser_normals_ && f < frames_; ++f) {
      const std::vector<Vec3> nv = meshNormals(f);
      for (std::size_t c = 0; c < corners; ++c) {
        const Vec3 r = rounded(nv[c]), r0 = rounded(still_normals[c]);
        mix(c, r);
        changes[c] = changes[c] || r.x != r0.x || r.y != r0.y || r.z != r0.z;
      }
    }
    // Smoothing groups: (point, signature) -> group; each group's track when it changes.
    std::map<std::pair<std::uint32_t, std::uint64_t>, std::size_t> group_of;
    std::vector<std::size_t> corner_group(corners), group_corner;
    for (std::size_t c = 0; c < corners; ++c) {
      auto [it, fresh] = group_of.try_emplace({corner_point[c], sig[c]}, group_corner.size());
      if (fresh) group_corner.push_back(c);
      corner_group[c] = it->second;
    }
    const std::size_t ng = group_corner.size();
    std::vector<int> gslot(ng, -1);
    std::size_t nchanging = 0;
    for (std::size_t g = 0; g < ng; ++g)
      if (changes[group_corner[g]]) gslot[g] = static_cast<int>(nchanging++);
    std::vector<std::vector<std::size_t>> nown(nchanging);
    std::vector<std::vector<float>> nown_values(nchanging);
    if (nchanging) {
      std::vector<std::vector<float>> tracks(nchanging);
      for (auto& t : tracks) t.reserve(frames_ * 3);
      for (std::size_t f = 0; f < frames_; ++f) {
        const std::vector<Vec3> nv = meshNormals(f);
        for (std::size_t g = 0; g < ng; ++g)
          if (gslot[g] >= 0) {
            const Vec3& x = nv[group_corner[g]];
            tracks[static_cast<std::size_t>(gslot[g])].insert(tracks[static_cast<std::size_t>(gslot[g])].end(), {x.x, x.y, x.z});
          }
      }
      // Reduced within what the two roundings leave of the tolerance.
      const double ntol = std::max(0.0, kNormalTolerance - 2 * 0.5 / kNormalScale);
      for (std::size_t k = 0; k < nchanging; ++k) {
        nown[k] = ownKeys(tracks[k], ntol);
        for (std::size_t f : nown[k])
          for (int c = 0; c < 3; ++c) nown_values[k].push_back(roundNormal(tracks[k][3 * f + c]));
      }
      // The normals one part alone holds are reduced together, as its points are (3b), keeping
      // the keys of the normals it shares with another part.
      std::vector<std::vector<std::size_t>> part_groups(part_faces.size());
      for (std::size_t p = 0; p < part_faces.size(); ++p)
        for (std::size_t fi : part_faces[p])
          for (std::size_t c = corner_start[fi]; c < corner_start[fi + 1]; ++c) part_groups[p].push_back(corner_group[c]);
      keyPartsTogether(part_groups, gslot, nown, nown_values, ntol,
                       [&](std::size_t k, std::size_t f, int c) { return tracks[k][3 * f + static_cast<std::size_t>(c)]; },
                       [](float v) { return roundNormal(v); });
    }
    // A group's normal at a frame: the arc between its own keys around it (clause 6.31).
    auto normalAt = [&](std::size_t g, std::size_t f) -> Vec3 {
      if (gslot[g] < 0) return rounded(still_normals[group_corner[g]]);
      const std::vector<std::size_t>& ks = nown[static_cast<std::size_t>(gslot[g])];
      const std::vector<float>& kv = nown_values[static_cast<std::size_t>(gslot[g])];
      const std::size_t j = spanOf(ks, f);
      const auto u = static_cast<float>(along(ks[j - 1], ks[j], f));
      return slerpNormal(Vec3(kv[3 * j - 3], kv[3 * j - 2], kv[3 * j - 1]), Vec3(kv[3 * j], kv[3 * j + 1], kv[3 * j + 2]), u);
    };

    struct Part {
      std::vector<std::uint32_t> points;  // mesh point of each part point
      std::vector<std::size_t> keys;      // frames of its CoordinateInterpolator (empty: still)
      std::vector<std::size_t> normal_keys;  // of its NormalInterpolator (empty: still)
      std::vector<std::size_t> groups;    // the smoothing group of each part normal
      std::vector<std::size_t> normal_of_corner;  // per part corner (part face order): its normal
    };
    std::vector<Part> parts(part_faces.size());
    for (std::size_t p = 0; p < parts.size(); ++p) {
      Part& pt = parts[p];
      std::vector<int> local(n, -1);
      std::map<std::size_t, std::size_t> local_group;
      std::set<std::size_t> keys, nkeys;
      for (std::size_t fi : part_faces[p])
        for (std::size_t c = 0; c < faces[fi].size(); ++c) {
          const auto v = static_cast<std::uint32_t>(faces[fi][c]);
          const std::size_t g = corner_group[corner_start[fi] + c];
          auto [it, fresh] = local_group.try_emplace(g, pt.groups.size());
          if (fresh) {
            pt.groups.push_back(g);
            if (gslot[g] >= 0) nkeys.insert(nown[static_cast<std::size_t>(gslot[g])].begin(), nown[static_cast<std::size_t>(gslot[g])].end());
          }
          pt.normal_of_corner.push_back(it->second);
          if (local[v] >= 0) continue;
          local[v] = static_cast<int>(pt.points.size());
          pt.points.push_back(v);
          if (slot[v] >= 0) keys.insert(own[static_cast<std::size_t>(slot[v])].begin(), own[static_cast<std::size_t>(slot[v])].end());
        }
      // In the mesh's order (a mesh that stays one part keeps its points as they were).
      std::sort(pt.points.begin(), pt.points.end());
      if (keys.size() > 1) pt.keys.assign(keys.begin(), keys.end());
      if (nkeys.size() > 1) pt.normal_keys.assign(nkeys.begin(), nkeys.end());
    }

    // Whether the split pays. A mesh whose every face moves, or whose parts would all need most
    // of its keys, is smaller as one interpolator over all its points with no normals (the
    // browser makes them from the whole mesh, so no seam needs them); the eyelids and lips of the
    // sample head are such meshes, the skin is not (docs/vrml-bake.md, Sizes). Both forms are
    // measured in characters: the still values, indices and keys as they would be printed, and
    // each key's values as long as the still ones they move from.
    // Measured once: not again in the form chosen here (browser_normals_, or fine_grid_, which
    // --parts smaller sets only for the split by keys it chose).
    if (o_.parts == VrmlBakeOptions::MeshParts::kSmaller && !fine_grid_ && !browser_normals_) {
      auto chars = [](float v) {  // printed packed, with its separator. Unit: characters.
        std::string s;
        appendFloatPacked(s, v);
        return static_cast<double>(s.size() + 1);
      };
      auto point_chars = [&](std::uint32_t v) {
        return chars(gridded(still[v].x, 0)) + chars(gridded(still[v].y, 1)) + chars(gridded(still[v].z, 2));
      };
      auto key_chars = [&](const std::vector<std::size_t>& ks) {
        double c = 0;
        for (std::size_t f : ks) c += chars(place_fraction_[f]);
        return c;
      };
      auto index_chars = [](std::size_t i) { return static_cast<double>(std::to_string(i).size() + 1); };
      // What a part's nodes and an interpolator with its ROUTEs take beside their numbers (a
      // new Shape, IndexedFaceSet, Coordinate and Normal with their field names and DEF names),
      // and the "-1", line break and indentation ending each face of an index list. Measured on
      // written files. Unit: characters.
      constexpr double kPartChars = 250, kInterpolatorChars = 200, kFaceEndChars = 10;
      double split = 0;
      for (std::size_t p = 0; p < parts.size(); ++p) {
        const Part& pt = parts[p];
        double pc = 0, nc = 0, ic = 0;
        for (std::uint32_t v : pt.points) pc += point_chars(v);
        for (std::size_t g : pt.groups) {
          const Vec3 r = rounded(still_normals[group_corner[g]]);
          nc += chars(r.x) + chars(r.y) + chars(r.z);
        }
        // The normalIndex (the coordIndex lists of the parts together are about the mesh's own).
        for (std::size_t c = 0; c < pt.normal_of_corner.size(); ++c) ic += index_chars(pt.normal_of_corner[c]);
        ic += kFaceEndChars * static_cast<double>(part_faces[p].size());
        split += kPartChars + pc * static_cast<double>(1 + pt.keys.size()) + key_chars(pt.keys) +
                 nc * static_cast<double>(1 + pt.normal_keys.size()) + key_chars(pt.normal_keys) + ic +
                 kInterpolatorChars * ((pt.keys.empty() ? 0 : 1) + (pt.normal_keys.empty() ? 0 : 1));
      }
      const std::vector<std::size_t> kept = pace_.keys;
      double pc = 0;
      for (std::uint32_t v = 0; v < n; ++v) pc += point_chars(v);
      const double whole = kInterpolatorChars + pc * static_cast<double>(1 + kept.size()) + key_chars(kept);
      // Two parts, the browser's normals in the moving one: every face that moves or touches one
      // that does in one part, whose seam with the still part is of points whose faces all stay
      // still, so its normals there never change; no moving seam, so no normal needs keys. The
      // moving points are keyed together (3b), the still part's normals written once.
      const double shared = [&] {
        std::vector<bool> in_moving(n, false), in_still(n, false);
        double ic = 0, nc = 0;
        for (std::size_t fi = 0; fi < faces.size(); ++fi)
          for (std::size_t c = 0; c < faces[fi].size(); ++c) {
            const auto v = static_cast<std::size_t>(faces[fi][c]);
            if (shared_moves[fi]) {
              in_moving[v] = true;
              continue;
            }
            ic += index_chars(v);  // a normalIndex entry about as long as the point's own index
            if (!in_still[v]) {
              const Vec3 r = rounded(still_normals[corner_start[fi] + c]);
              nc += chars(r.x) + chars(r.y) + chars(r.z);
            }
            in_still[v] = true;
          }
        std::vector<std::size_t> moving_keys;
        if (o_.pace) {
          moving_keys = reduceOnPace(morph.points.values, frames_, 3 * nm, reductionTolerance(), pace_);
        } else {
          std::set<std::size_t> u;
          for (const auto& ks : own) u.insert(ks.begin(), ks.end());
          moving_keys.assign(u.begin(), u.end());
        }
        double mc = 0, sc = 0;
        for (std::uint32_t v = 0; v < n; ++v) {
          if (in_moving[v]) mc += point_chars(v);
          if (in_still[v]) sc += point_chars(v);
        }
        return 2 * kPartChars + kInterpolatorChars + mc * static_cast<double>(1 + moving_keys.size()) +
               key_chars(moving_keys) + sc + nc + ic;
      }();
      if (whole <= split && whole <= shared) {
        wholeMesh(morph, kept, &holder, shape);
        return true;
      }
      if (shared < split) {
        browser_normals_ = true;
        const bool done = splitMesh(morph, ifs, shape, holder);
        browser_normals_ = false;
        return done;
      }
      // The split by keys: its seams between moving parts are written twice, each copy rounded
      // twice, so it gets the finer grid (setGrid), and the pace and keys made for it.
      if (grid_ && !fine_grid_) {
        fine_grid_ = true;
        setGrid(mesh, morph, true);
        setPace(morph);
        const bool done = splitMesh(morph, ifs, shape, holder);
        fine_grid_ = false;
        return done;
      }
    }

    // 5. The nodes: the mesh's own Shape, IndexedFaceSet and Coordinate hold the first part; the
    // others are new Shapes beside it sharing its Appearance.
    wrapInGrid(holder, shape, mesh);
    Node* appearance = shape->child("appearance");
    if (appearance && appearance->def_name.empty() && parts.size() > 1)
      appearance->def_name = uniqueName("IFACE_" + nameFor(keys_.key_of.at(shape)) + "_appearance");
    std::size_t placed = 0;
    const std::string base = "IFACE_" + nameFor(mesh.key);
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const Part& pt = parts[p];
      Node* face_set = ifs;
      Node* part_coord = coord;
      Node* part_color = color;
      Node* part_tex = tex;
      if (p > 0) {
        Node* s = node("Shape");
        if (appearance) s->set("appearance", FieldValue::ofNodes(FieldType::SFNode, {appearance}));
        face_set = node("IndexedFaceSet");
        for (const char* f : {"ccw", "solid", "convex", "colorPerVertex"}) face_set->set(f, ifs->value(f));
        if (browser_normals_ && part_moves[p])
          for (const char* f : {"creaseAngle", "normalPerVertex"}) face_set->set(f, ifs->value(f));
        s->set("geometry", FieldValue::ofNodes(FieldType::SFNode, {face_set}));
        part_coord = node("Coordinate", base + "_part" + std::to_string(p));
        face_set->set("coord", FieldValue::ofNodes(FieldType::SFNode, {part_coord}));
        if (color) {
          part_color = node("Color", base + "_colors" + std::to_string(p));  // named: colors() may route to it
          face_set->set("color", FieldValue::ofNodes(FieldType::SFNode, {part_color}));
        }
        if (tex) {
          part_tex = node("TextureCoordinate");
          face_set->set("texCoord", FieldValue::ofNodes(FieldType::SFNode, {part_tex}));
        }
        insertAfter(holder, shape, placed, s);
      }
      std::vector<std::int32_t> local(n, -1);
      std::vector<float> pts, cols, tcs;
      for (std::size_t k = 0; k < pt.points.size(); ++k) {
        const std::uint32_t v = pt.points[k];
        local[v] = static_cast<std::int32_t>(k);
        pts.insert(pts.end(), {still[v].x, still[v].y, still[v].z});
        if (colors) cols.insert(cols.end(), colors->begin() + 3 * v, colors->begin() + 3 * v + 3);
        if (uvs && !tex_indexed) tcs.insert(tcs.end(), uvs->begin() + 2 * v, uvs->begin() + 2 * v + 2);
      }
      std::vector<std::int32_t> ci, ni;
      std::size_t corner = 0;
      for (std::size_t fi : part_faces[p]) {
        for (std::int32_t v : faces[fi]) {
          ci.push_back(local[static_cast<std::size_t>(v)]);
          ni.push_back(static_cast<std::int32_t>(pt.normal_of_corner[corner++]));
        }
        ci.push_back(-1);
        ni.push_back(-1);
      }
      toGrid(pts);
      part_coord->set("point", FieldValue::ofFloats(FieldType::MFVec3f, pts));
      face_set->set("coordIndex", FieldValue::ofInts(FieldType::MFInt32, ci));
      if (part_color) {
        part_color->set("color", FieldValue::ofFloats(FieldType::MFColor, cols));
        // colors() drives each part's copy of the colours the rig changes (the moving cheeks
        // blush too), by the mesh's point indices each part holds.
        color_parts_[color].push_back({part_color, pt.points});
      }
      if (part_tex && tex_indexed) {
        // The part's own texture coordinates: those its corners use, in the order first used.
        std::map<std::int32_t, std::int32_t> tlocal;
        std::vector<std::int32_t> ti;
        for (std::size_t fi : part_faces[p]) {
          for (std::int32_t t : tex_faces[fi]) {
            auto [it, fresh] = tlocal.try_emplace(t, static_cast<std::int32_t>(tlocal.size()));
            if (fresh) tcs.insert(tcs.end(), all_uvs.begin() + 2 * t, all_uvs.begin() + 2 * t + 2);
            ti.push_back(it->second);
          }
          ti.push_back(-1);
        }
        face_set->set("texCoordIndex", FieldValue::ofInts(FieldType::MFInt32, ti));
      }
      if (part_tex) part_tex->set("point", FieldValue::ofFloats(FieldType::MFVec2f, tcs));
      std::vector<float> nv0;
      for (std::size_t g : pt.groups) {
        const Vec3 r = rounded(still_normals[group_corner[g]]);
        nv0.insert(nv0.end(), {r.x, r.y, r.z});
      }
      // The moving part of the two-part form has the browser's normals (clause 6.23, from its
      // creaseAngle); every other part its own.
      const bool browsers = browser_normals_ && part_moves[p];
      Node* normal = nullptr;
      if (!browsers) {
        normal = node("Normal", pt.normal_keys.empty() ? "" : base + "_normals" + (p ? std::to_string(p) : ""));
        normal->set("vector", FieldValue::ofFloats(FieldType::MFVec3f, nv0));
        face_set->set("normal", FieldValue::ofNodes(FieldType::SFNode, {normal}));
        face_set->set("normalIndex", FieldValue::ofInts(FieldType::MFInt32, ni));
        face_set->set("normalPerVertex", FieldValue::ofBool(true));
      }
      if (report_) {
        VrmlBakeReport::Part rp;
        rp.mesh = mesh.key;
        rp.points = pt.points.size();
        rp.keys = pt.keys.size();
        rp.normal_keys = pt.normal_keys.size();
        rp.browser_normals = browsers;
        report_->parts.push_back(rp);
      }
      if (!pt.keys.empty()) {
        std::vector<float> values;
        values.reserve(pt.keys.size() * pt.points.size() * 3);
        for (std::size_t f : pt.keys)
          for (std::uint32_t v : pt.points) {
            const Vec3 q = at(v, f);
            values.insert(values.end(), {roundPos(q.x), roundPos(q.y), roundPos(q.z)});
          }
        toGrid(values);
        route(pacedInterpolator("CoordinateInterpolator", base + "_anim" + (p ? std::to_string(p) : ""), pt.keys, values),
              "value_changed", part_coord, "set_point");
      }
      if (normal && !pt.normal_keys.empty()) {
        std::vector<float> values;
        values.reserve(pt.normal_keys.size() * pt.groups.size() * 3);
        for (std::size_t f : pt.normal_keys)
          for (std::size_t g : pt.groups) {
            const Vec3 q = rounded(normalAt(g, f));
            values.insert(values.end(), {q.x, q.y, q.z});
          }
        route(pacedInterpolator("NormalInterpolator", base + "_normals_anim" + (p ? std::to_string(p) : ""), pt.normal_keys, values),
              "value_changed", normal, "set_vector");
      }
    }
    return true;
  }

  // For each IndexedFaceSet with explicit normals on this Coordinate: the normals at these points.
  void explicitNormals(Node* coord, const std::vector<Vec3>& pts) {
    for (const auto& [key, n] : keys_.ordered) {
      if (!n->type->builtin || n->type->name != "IndexedFaceSet" || n->child("coord") != coord || !n->child("normal")) continue;
      std::vector<Vec3> v = recomputeExplicitNormals(*n, pts);
      auto& track = normal_tracks_[n];
      for (const Vec3& x : v) track.insert(track.end(), {x.x, x.y, x.z});
    }
  }

  // One field of a Script-bodied PROTO's interface: declared on the PROTO and on the Script of
  // its body, the Script's field IS'd to the PROTO's of that name (clause 4.8.3).
  static void declareScriptField(ProtoDecl* proto, Node* script, Access a, FieldType t, const std::string& name) {
    FieldDecl d;
    d.name = name;
    d.type = t;
    d.access = a;
    d.default_value = FieldValue(t);
    script->script_fields.push_back(d);
    FieldEntry en;
    en.declaration = true;
    en.index = script->interfaceSize() - 1;
    en.is_ref = name;
    script->entries.push_back(en);
    d.has_default = a == Access::kField;
    proto->type.fields.push_back(d);
  }

  // A field of the Script's own (not in the PROTO's interface): CastleScript's variables.
  static void scriptLocal(Node* script, FieldType t, const std::string& name) {
    FieldDecl d;
    d.name = name;
    d.type = t;
    d.access = Access::kField;
    d.default_value = FieldValue(t);
    d.has_default = true;
    script->script_fields.push_back(d);
    FieldEntry en;
    en.declaration = true;
    en.index = script->interfaceSize() - 1;
    en.value = FieldValue(t);
    script->entries.push_back(en);
  }

  // The compact form: a PROTO whose Script adds the sparse offsets times the weights; each moving
  // mesh's weights (its expressions, reduced together) come from one CoordinateInterpolator, three
  // weights to a vector, as one event a frame (docs/vrml-bake.md).
  void compactMeshes() {
    ProtoDecl* proto = scene_->newProto();
    proto->name = "InterFaceBlend";
    proto->type.name = proto->name;
    // The same interface on the PROTO and on the Script of its body, each Script field IS'd to
    // the PROTO's of that name (clause 4.8.3).
    Node* script = scene_->newNode(builtinNodeType("Script"));
    auto decl = [&](Access a, FieldType t, const std::string& name) { declareScriptField(proto, script, a, t, name); };
    decl(Access::kField, FieldType::MFVec3f, "base");
    decl(Access::kField, FieldType::MFInt32, "counts");
    decl(Access::kField, FieldType::MFInt32, "indices");
    decl(Access::kField, FieldType::MFVec3f, "offsets");
    decl(Access::kEventIn, FieldType::MFVec3f, "set_weights");
    decl(Access::kEventOut, FieldType::MFVec3f, "points_changed");
    // One weight event carries them all, so the blend runs once a frame without relying on
    // eventsProcessed (which Castle Game Engine's CastleScript does not call).
    const std::string js =
        "javascript:\n"
        "  // The mesh's weights, three to a vector (counts[e] offsets for the e-th): base + the sum\n"
        "  // of weight x offset (paper section 3).\n"
        "  function set_weights(v) {\n"
        "    var p = new MFVec3f();\n"
        "    p.length = base.length;\n"
        "    for (var i = 0; i < base.length; i++) p[i] = new SFVec3f(base[i].x, base[i].y, base[i].z);\n"
        "    var k = 0;\n"
        "    for (var e = 0; e < counts.length; e++) {\n"
        "      var c = counts[e], a = v[Math.floor(e / 3)], r = e % 3, we = r == 0 ? a.x : r == 1 ? a.y : a.z;\n"
        "      if (we != 0) for (var j = 0; j < c; j++) { var n = indices[k + j]; p[n] = p[n].add(offsets[k + j].multiply(we)); }\n"
        "      k += c;\n"
        "    }\n"
        "    points_changed = p;\n"
        "  }\n";
    // The same in CastleScript (the url a browser without ECMAScript takes next, clause 6.40), one
    // block per expression place, as it has no integer division to unpack the vectors with; it
    // declares no variables, so the Script has fields of its own for them.
    std::size_t most = 0;
    for (const BakedMorph& morph : baked_.morphs)
      if (!morph.moved.empty()) most = std::max(most, morph.expressions.size());
    for (const char* name : {"cs_k", "cs_c", "cs_j", "cs_n"}) scriptLocal(script, FieldType::SFInt32, name);
    scriptLocal(script, FieldType::SFFloat, "cs_w");
    scriptLocal(script, FieldType::MFVec3f, "cs_p");
    std::string cs =
        "castlescript:\n"
        "function set_weights(value, timestamp)\n"
        "  cs_p := base;\n"
        "  cs_k := 0;\n";
    for (std::size_t e = 0; e < most; ++e) {
      const std::string es = std::to_string(e);
      cs += "  when(array_get_count(counts) > " + es + ",\n"
            "    (cs_c := array_get(counts, " + es + ");\n"
            "     cs_w := vector_get(array_get(value, " + std::to_string(e / 3) + "), " + std::to_string(e % 3) + ");\n"
            "     when(cs_w <> 0.0,\n"
            "       for(cs_j, cs_k, cs_k + cs_c - 1,\n"
            "         (cs_n := array_get(indices, cs_j);\n"
            "          array_set(cs_p, cs_n, array_get(cs_p, cs_n) + array_get(offsets, cs_j) * cs_w))));\n"
            "     cs_k := cs_k + cs_c));\n";
    }
    cs += "  points_changed := cs_p\n";
    script->set("url", FieldValue::ofStrings(FieldType::MFString, {js, cs}));
    proto->body.statements.push_back({Statement::Kind::kNode, script, nullptr, nullptr});
    scene_->root.statements.insert(scene_->root.statements.begin(), {Statement::Kind::kProto, nullptr, proto, nullptr});

    for (const BakedMorph& morph : baked_.morphs) {
      if (morph.moved.empty()) continue;  // recoloured only (colors())
      const std::uint32_t m = morph.mesh;
      const RigMesh& mesh = rig_.meshes()[m];
      Node* blend = scene_->newNode(&proto->type);
      blend->def_name = uniqueName("IFACE_" + nameFor(mesh.key) + "_blend");
      std::vector<float> base;
      for (const Vec3& p : mesh.points) base.insert(base.end(), {p.x, p.y, p.z});
      // Per expression of the mesh, in the order of its weights.
      std::vector<std::int32_t> counts, indices;
      std::vector<float> offsets;
      for (std::uint32_t e : morph.expressions) {
        counts.push_back(0);
        for (const MeshDelta& md : rig_.expressions()[e].meshes) {
          if (md.mesh != m) continue;
          counts.back() = static_cast<std::int32_t>(md.indices.size());
          for (std::size_t i = 0; i < md.indices.size(); ++i) {
            indices.push_back(static_cast<std::int32_t>(md.indices[i]));
            offsets.insert(offsets.end(), {md.offsets[i].x, md.offsets[i].y, md.offsets[i].z});
          }
        }
      }
      blend->set("base", FieldValue::ofFloats(FieldType::MFVec3f, base));
      blend->set("counts", FieldValue::ofInts(FieldType::MFInt32, counts));
      blend->set("indices", FieldValue::ofInts(FieldType::MFInt32, indices));
      blend->set("offsets", FieldValue::ofFloats(FieldType::MFVec3f, offsets));
      addRoot(blend);
      // The mesh's weights at their kept keys, padded with zeros to whole vectors.
      const std::size_t k = morph.expressions.size(), padded = (k + 2) / 3 * 3;
      std::vector<float> values;
      values.reserve(morph.weights.keys.size() * padded);
      for (std::size_t f : morph.weights.keys) {
        const float* row = morph.weights.values.data() + f * morph.weights.comps;
        values.insert(values.end(), row, row + k);
        values.insert(values.end(), padded - k, 0.0f);
      }
      Node* weights = interpolator("CoordinateInterpolator", "IFACE_" + nameFor(mesh.key) + "_weights", morph.weights.keys, values);
      route(weights, "value_changed", blend, "set_weights");
      route(blend, "points_changed", keys_.by_key.at(mesh.key), "set_point");
    }
  }

  // Orientation/Position interpolators for the Transforms that expressions move (the tracks
  // that vary; all on the transform's one set of keys).
  void rigid() {
    for (const BakedRigid& r : baked_.rigid) {
      Node* target = keys_.by_key.at(rig_.transforms()[r.transform].key);
      std::string base = "IFACE_" + nameFor(rig_.transforms()[r.transform].key);
      if (r.rotation.varies()) {
        std::vector<float> values;
        for (std::size_t f : r.rotation.keys) {
          const float* q4 = r.rotation.values.data() + 4 * f;
          Quat q{q4[3], q4[0], q4[1], q4[2]};
          double ax, ay, az, angle;
          q.toAxisAngle(ax, ay, az, angle);
          values.insert(values.end(), {static_cast<float>(ax), static_cast<float>(ay), static_cast<float>(az), static_cast<float>(angle)});
        }
        route(interpolator("OrientationInterpolator", base + "_rotation", r.rotation.keys, values), "value_changed", target,
              "set_rotation");
      }
      if (r.translation.varies())
        route(interpolator("PositionInterpolator", base + "_translation", r.translation), "value_changed", target,
              "set_translation");
      if (r.scale.varies())
        route(interpolator("PositionInterpolator", base + "_scale", r.scale), "value_changed", target, "set_scale");
    }
  }

  // Other numeric fields (a Material colour): Color / Scalar / Position interpolators.
  void fields() {
    for (const BakedField& bf : baked_.fields) {
      const RigField& rf = rig_.fields()[bf.field];
      const char* type = rf.type == FieldType::SFColor ? "ColorInterpolator"
                         : rf.type == FieldType::SFFloat ? "ScalarInterpolator"
                         : rf.type == FieldType::SFVec3f ? "PositionInterpolator"
                                                         : nullptr;
      Node* target = keys_.by_key.at(rf.node_key);
      if (!type) {
        sink_.warning(target->loc, std::string(fieldTypeName(rf.type)) + " field '" + rf.field + "' of '" + rf.node_key +
                                       "' changes, but VRML97 has no interpolator for it: not baked");
        continue;
      }
      route(interpolator(type, "IFACE_" + nameFor(rf.node_key) + "_" + rf.field, bf.track), "value_changed", target,
            "set_" + rf.field);
    }
  }

  // Colour deltas (docs/vrml-bake.md): a Material colour is a ColorInterpolator (clause 6.13) of
  // the sRGB-encoded posed colour, a Color node's colours an InterFaceColors instance.
  void colors() {
    for (const BakedColor& bc : baked_.colors) {
      const RigColor& rc = rig_.colors()[bc.color];
      Node* target = keys_.by_key.at(rc.node_key);
      if (rc.is_material) {
        if (!bc.srgb.varies()) continue;  // the weights leave it at its canonical colour
        route(interpolator("ColorInterpolator", "IFACE_" + nameFor(rc.node_key) + "_" + rc.field, bc.srgb), "value_changed",
              target, "set_" + rc.field);
        continue;
      }
      if (bc.srgb.keys.empty()) {
        sink_.warning(target->loc, "the colours of Color node '" + rc.node_key +
                                       "' change, but the baked animation was made without them (BakeContent::colors): "
                                       "they stay canonical");
        continue;
      }
      if (!bc.srgb.varies()) continue;
      // A Color node's colours: VRML97 has no interpolator for MFColor (clause 6.13's
      // ColorInterpolator sends one SFColor), and nothing Script-free can replace a node's
      // MFColor by parts or switch between Color nodes (no interpolator sends an SFNode or an
      // SFInt32). So one small Script PROTO interpolates the changed colours between the kept
      // keys, exactly as an interpolator would (clause 4.6.8), and sends the whole list
      // (docs/vrml-bake.md).
      std::vector<float> key;
      for (std::size_t f : bc.srgb.keys) key.push_back(fractions_[f]);
      const std::vector<float> values = bc.srgb.keyValues();  // keys x changed x 3
      auto split = color_parts_.find(target);
      if (split == color_parts_.end()) {
        std::vector<std::int32_t> indices(bc.changed.begin(), bc.changed.end());
        colorBlend(rc.node_key, target, key, values, indices);
        continue;
      }
      // A split mesh: each part's Color holds the colours of its points (part-local order); its
      // blend takes the changed ones among them.
      std::unordered_map<std::uint32_t, std::size_t> slot;  // colour index -> position in changed
      for (std::size_t c = 0; c < bc.changed.size(); ++c) slot[bc.changed[c]] = c;
      for (const ColorPart& part : split->second) {
        std::vector<std::int32_t> indices;
        std::vector<std::size_t> from;
        for (std::size_t k = 0; k < part.points.size(); ++k)
          if (auto it = slot.find(part.points[k]); it != slot.end()) {
            indices.push_back(static_cast<std::int32_t>(k));
            from.push_back(it->second);
          }
        if (indices.empty()) continue;
        std::vector<float> part_values;
        part_values.reserve(key.size() * from.size() * 3);
        const std::size_t row = bc.changed.size() * 3;
        for (std::size_t kf = 0; kf < key.size(); ++kf)
          for (std::size_t c : from)
            part_values.insert(part_values.end(), values.begin() + static_cast<std::ptrdiff_t>(kf * row + 3 * c),
                               values.begin() + static_cast<std::ptrdiff_t>(kf * row + 3 * c + 3));
        colorBlend(rc.node_key, part.color, key, part_values, indices);
      }
    }
  }

  // One InterFaceColors instance driving `target`'s colours at `indices` through the keys.
  void colorBlend(const std::string& node_key, Node* target, const std::vector<float>& key,
                  const std::vector<float>& values, const std::vector<std::int32_t>& indices) {
    Node* blend = scene_->newNode(&colorProto()->type);
    blend->def_name = uniqueName("IFACE_" + nameFor(node_key) + "_colors");
    std::vector<float> base;
    for (float v : target->value("color").floats()) base.push_back(v);
    blend->set("key", FieldValue::ofFloats(FieldType::MFFloat, key));
    blend->set("keyValue", FieldValue::ofFloats(FieldType::MFColor, values));
    blend->set("base", FieldValue::ofFloats(FieldType::MFColor, base));
    blend->set("indices", FieldValue::ofInts(FieldType::MFInt32, indices));
    addRoot(blend);
    route(clock_, "fraction_changed", blend, "set_fraction");
    route(blend, "color_changed", target, "set_color");
    if (report_) {
      ++report_->interpolators;
      report_->keys += key.size();
    }
  }

  // PROTO InterFaceColors: an interpolator for the changed entries of an MFColor (declared once).
  ProtoDecl* colorProto() {
    if (color_proto_) return color_proto_;
    ProtoDecl* proto = scene_->newProto();
    proto->name = "InterFaceColors";
    proto->type.name = proto->name;
    Node* script = scene_->newNode(builtinNodeType("Script"));
    auto decl = [&](Access a, FieldType t, const std::string& name) { declareScriptField(proto, script, a, t, name); };
    decl(Access::kEventIn, FieldType::SFFloat, "set_fraction");
    decl(Access::kField, FieldType::MFFloat, "key");
    decl(Access::kField, FieldType::MFColor, "keyValue");
    decl(Access::kField, FieldType::MFColor, "base");
    decl(Access::kField, FieldType::MFInt32, "indices");
    decl(Access::kEventOut, FieldType::MFColor, "color_changed");
    const std::string js =
        "javascript:\n"
        "  // Clause 4.6.8: before the first key the first value, after the last the last, between\n"
        "  // two keys linearly; keyValue holds indices.length colours per key.\n"
        "  function set_fraction(f) {\n"
        "    var n = indices.length, k = key.length;\n"
        "    if (k == 0) return;\n"
        "    var i = 0, u = 0;\n"
        "    if (f <= key[0]) { i = 0; u = 0; }\n"
        "    else if (f >= key[k - 1]) { i = k - 1; u = 0; }\n"
        "    else { while (i + 1 < k - 1 && f >= key[i + 1]) i++; u = (f - key[i]) / (key[i + 1] - key[i]); }\n"
        "    var c = new MFColor();\n"
        "    c.length = base.length;\n"
        "    for (var j = 0; j < base.length; j++) c[j] = new SFColor(base[j].r, base[j].g, base[j].b);\n"
        "    for (var j = 0; j < n; j++) {\n"
        "      var a = keyValue[i * n + j], b = u > 0 ? keyValue[(i + 1) * n + j] : a;\n"
        "      c[indices[j]] = new SFColor(a.r + (b.r - a.r) * u, a.g + (b.g - a.g) * u, a.b + (b.b - a.b) * u);\n"
        "    }\n"
        "    color_changed = c;\n"
        "  }\n";
    // The same in CastleScript, the url a browser without ECMAScript takes next (clause 6.40: the
    // first url the browser supports): Castle Game Engine runs no ECMAScript but this, so its
    // faces blush too. CastleScript declares no variables: the Script's own fields serve.
    for (const char* name : {"cs_n", "cs_k", "cs_i", "cs_j"}) scriptLocal(script, FieldType::SFInt32, name);
    scriptLocal(script, FieldType::SFFloat, "cs_u");
    scriptLocal(script, FieldType::SFColor, "cs_a");
    scriptLocal(script, FieldType::SFColor, "cs_b");
    scriptLocal(script, FieldType::MFColor, "cs_c");
    const std::string cs =
        "castlescript:\n"
        "function set_fraction(value, timestamp)\n"
        "  cs_n := array_get_count(indices);\n"
        "  cs_k := array_get_count(key);\n"
        "  when(cs_k > 0,\n"
        "    (cs_i := 0;\n"
        "     cs_u := 0.0;\n"
        "     if(value <= array_get(key, 0), cs_i := 0,\n"
        "       if(value >= array_get(key, cs_k - 1), cs_i := cs_k - 1,\n"
        "         (while(and(cs_i + 1 < cs_k - 1, value >= array_get(key, cs_i + 1)), cs_i := cs_i + 1);\n"
        "          cs_u := (value - array_get(key, cs_i)) / (array_get(key, cs_i + 1) - array_get(key, cs_i)))));\n"
        "     cs_c := base;\n"
        "     for(cs_j, 0, cs_n - 1,\n"
        "       (cs_a := array_get(keyValue, cs_i * cs_n + cs_j);\n"
        "        cs_b := if(cs_u > 0.0, array_get(keyValue, (cs_i + 1) * cs_n + cs_j), cs_a);\n"
        "        array_set(cs_c, array_get(indices, cs_j), cs_a + (cs_b - cs_a) * cs_u)));\n"
        "     color_changed := cs_c))\n";
    script->set("url", FieldValue::ofStrings(FieldType::MFString, {js, cs}));
    proto->body.statements.push_back({Statement::Kind::kNode, script, nullptr, nullptr});
    scene_->root.statements.insert(scene_->root.statements.begin(), {Statement::Kind::kProto, nullptr, proto, nullptr});
    color_proto_ = proto;
    return proto;
  }

  const FaceRig& rig_;
  const BakedAnimation& baked_;
  const VrmlBakeOptions& o_;
  VrmlBakeReport* report_;
  DiagnosticSink& sink_;
  std::unique_ptr<Scene> scene_;
  NodeKeys keys_;
  std::set<std::string> names_;
  std::size_t frames_ = 0;
  std::vector<float> fractions_;
  Node* clock_ = nullptr;
  ProtoDecl* color_proto_ = nullptr;
  // The parts of a split mesh's Color node: each part's Color and the mesh points it holds.
  struct ColorPart {
    Node* color;
    std::vector<std::uint32_t> points;
  };
  std::map<const Node*, std::vector<ColorPart>> color_parts_;
  std::map<const Node*, std::vector<float>> normal_tracks_;
  // The mesh being written (meshes()): its pace, each frame's place as a fraction of the clip,
  // and the pace's ScalarInterpolator once made.
  Pace pace_;
  std::uint32_t pace_mesh_ = 0;
  std::vector<float> place_fraction_;
  Node* pace_node_ = nullptr;
  bool grid_ = false;              // the mesh being written is on its grid (setGrid)
  bool browser_normals_ = false;   // splitMesh is writing the two-part form (the browser's normals)
  bool fine_grid_ = false;         // the grid's step is the decimals' (setGrid)
  double grid_origin_[3] = {0, 0, 0};  // its centre. Unit: grid steps (1 / pos_scale_ scene units).
  int decimals_ = 9;       // of the written points. Unit: decimal places.
  double pos_scale_ = 1e9;  // the mesh being written's rounding: 10^decimals_, or its grid's. Unit: per scene unit.
  double decimal_scale_ = 1e9;  // 10^decimals_. Unit: per scene unit.
};

}  // namespace

bool meshPartsNamed(std::string_view name, VrmlBakeOptions::MeshParts& out) {
  using MP = VrmlBakeOptions::MeshParts;
  if (name == "smaller") out = MP::kSmaller;
  else if (name == "split") out = MP::kSplit;
  else if (name == "shared") out = MP::kShared;
  else if (name == "whole") out = MP::kWhole;
  else return false;
  return true;
}

BakeContent vrmlBakeContent(const VrmlBakeOptions& opts) {
  BakeContent c;
  c.points = !opts.compact;
  c.colors = true;  // both forms interpolate the changed colours (InterFaceColors)
  return c;
}

std::unique_ptr<Scene> bakeToVrml(const FaceRig& rig, const BakedAnimation& baked, const VrmlBakeOptions& opts,
                                  VrmlBakeReport* report, DiagnosticSink& sink) {
  VrmlBaker b(rig, baked, opts, report, sink);
  return b.run();
}

std::unique_ptr<Scene> bakeToVrml(const FaceRig& rig, const anim::WeightTimeline& timeline, const VrmlBakeOptions& opts,
                                  VrmlBakeReport* report, DiagnosticSink& sink) {
  auto baked = BakedAnimation::make(rig, timeline, opts.tolerance, vrmlBakeContent(opts), sink);
  if (!baked) return nullptr;
  return bakeToVrml(rig, *baked, opts, report, sink);
}

}  // namespace iface
