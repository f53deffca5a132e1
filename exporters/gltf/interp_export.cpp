// Legacy VRML animation to glTF: TimeSensor -> interpolator -> ROUTE graphs (clauses 4.10, 6.50
// and the interpolator nodes of clause 6) become glTF animations. Position, Orientation and
// Scalar/Color interpolators on Transforms and Materials become channels; a CoordinateInterpolator
// becomes one morph target per key driven by a weights channel that is exact at the keys and
// linear between them, like the VRML original. docs/gltf.md, "VRML animation".
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "exporters/gltf/builder.h"
#include "iface/geom/flatten.h"
#include "iface/rig/normals.h"
#include "iface/scene/interpolate.h"
#include "iface/scene/field_values.h"

namespace iface::gltf_detail {

namespace {

bool isInterpolator(const Node* n) {
  const std::string& t = n->type->name;
  return n->type->builtin && t.size() > 12 && t.compare(t.size() - 12, 12, "Interpolator") == 0;
}

bool isTimeSensor(const Node* n) { return n->type->builtin && n->type->name == "TimeSensor"; }

std::string label(const Node* n) { return n->type->name + (n->def_name.empty() ? "" : " '" + n->def_name + "'"); }

Quat q4(const std::array<float, 4>& a) { return Quat::fromAxisAngle(a[0], a[1], a[2], a[3]); }

// A ProximitySensor whose box encloses the world sends enterTime at load (clause 6.38: it "can be
// used to start up animations ... as soon as a world is loaded"); routed to a TimeSensor's
// startTime it starts that sensor at load, as a glTF clip starts. "Encloses the world": a box of
// at least kWorldBox in every direction (what `iface bake --loop` writes is 1e9).
constexpr double kWorldBox = 1e6;  // Unit: scene units.
bool startsAtLoad(const Route& r) {
  if (!r.from->type->builtin || r.from->type->name != "ProximitySensor" || r.from_event != "enterTime") return false;
  if (r.to_event != "set_startTime" && r.to_event != "startTime") return false;
  const auto& size = r.from->value("size").floats();
  return size.size() == 3 && size[0] >= kWorldBox && size[1] >= kWorldBox && size[2] >= kWorldBox;
}

}  // namespace

std::vector<const Route*> sceneRoutes(const Scene& s) {
  std::vector<const Route*> out;
  for (const Statement& st : s.root.statements)
    if (st.kind == Statement::Kind::kRoute) out.push_back(st.route);
  // Routes inside node bodies are rare: when no node of the file (proto bodies included) has one,
  // the walk of the scene graph (a twentieth of a many-shape conversion, made four times) finds none.
  bool inner = false;
  for (const Node& n : s.allNodes()) inner = inner || !n.inner.empty();
  if (!inner) return out;
  forEachNode(s.root, false, [&](Node* n) {
    for (const auto& [at, st] : n->inner)
      if (st.kind == Statement::Kind::kRoute) out.push_back(st.route);
  });
  return out;
}

// What the scene's routes animate, found before the nodes are exported (so that the nodes that
// are converted are not reported as lost).
void Builder::analyseAnimation(const Scene& s) {
  const std::vector<const Route*> routes = sceneRoutes(s);
  std::map<const Node*, std::vector<const Route*>> from;  // routes by source node
  for (const Route* r : routes)
    if (r->from && r->to) from[r->from].push_back(r);
  std::set<const Node*> sensor_started, script_driven;
  std::vector<const Route*> load_starts;
  for (const Route* r : routes) {
    if (!r->from || !r->to) continue;
    if (isTimeSensor(r->to) && startsAtLoad(*r)) load_starts.push_back(r);
    if (isTimeSensor(r->to) && (r->to_event == "set_startTime" || r->to_event == "startTime" ||
                                r->to_event == "set_stopTime" || r->to_event == "set_enabled") &&
        !startsAtLoad(*r))
      sensor_started.insert(r->to);
    if (isInterpolator(r->to) && (r->to_event == "set_fraction") && !isTimeSensor(r->from)) script_driven.insert(r->to);
  }
  // Paces: a ScalarInterpolator that only a TimeSensor drives, feeding the set_fraction of a
  // Coordinate- or NormalInterpolator that nothing else drives (the paced meshes of a plain bake,
  // docs/vrml-bake.md; the normals are recomputed in glTF anyway). The chain is carried as one
  // track; other interpolators fed by a ScalarInterpolator stay reported below.
  std::map<const Node*, int> drivers;  // routes into each node's set_fraction
  for (const Route* r : routes)
    if (r->to && (r->to_event == "set_fraction" || r->to_event == "fraction")) ++drivers[r->to];
  std::map<const Node*, const Route*> paced;  // interpolator -> the route from its pace
  for (const Route* r : routes) {
    if (!r->from || !r->to || !isInterpolator(r->from) || r->from->type->name != "ScalarInterpolator") continue;
    if (r->from_event != "value_changed" || r->to_event != "set_fraction" ||
        (r->to->type->name != "CoordinateInterpolator" && r->to->type->name != "NormalInterpolator"))
      continue;
    if (!script_driven.count(r->from) && drivers[r->to] == 1) paced[r->to] = r;
  }
  for (const auto& [interp, r] : paced) script_driven.erase(interp);
  // Each interpolator a sensor drives, directly or through its pace.
  std::vector<std::pair<const Route*, const Route*>> driven;  // (sensor route, pace route or nullptr)
  for (const Route* r : routes) {
    if (!r->from || !r->to || !isTimeSensor(r->from) || !isInterpolator(r->to)) continue;
    if (r->from_event != "fraction_changed" || r->to_event != "set_fraction") continue;
    if (script_driven.count(r->to)) continue;  // also driven by something else: reported below
    driven.push_back({r, nullptr});
    for (const Route* p : from[r->to])
      if (paced.count(p->to) && paced.at(p->to) == p) driven.push_back({r, p});
  }
  for (const auto& [r, via] : driven) {
    const Node* interp = via ? via->to : r->to;
    // Where the interpolator's value goes.
    for (const Route* out : from[interp]) {
      if (out->from_event != "value_changed" && out->from_event != "value") continue;
      AnimTrack t;
      t.sensor = r->from;
      t.pace = via ? r->to : nullptr;
      t.interp = interp;
      t.target = out->to;
      t.field = out->to_event.rfind("set_", 0) == 0 ? out->to_event.substr(4) : out->to_event;
      t.routes = {r, out};
      if (via) t.routes.push_back(via);
      const std::string& it = t.interp->type->name;
      const std::string& nt = t.target->type->builtin ? t.target->type->name : "";
      bool ok = (nt == "Transform" && ((it == "PositionInterpolator" && (t.field == "translation" || t.field == "scale" || t.field == "center")) ||
                                        (it == "OrientationInterpolator" && (t.field == "rotation" || t.field == "scaleOrientation")))) ||
                (nt == "Material" && ((it == "ColorInterpolator" && (t.field == "diffuseColor" || t.field == "emissiveColor")) ||
                                      (it == "ScalarInterpolator" && t.field == "transparency"))) ||
                (nt == "Coordinate" && it == "CoordinateInterpolator" && t.field == "point") ||
                (nt == "Normal" && it == "NormalInterpolator" && t.field == "vector");
      if (!ok) continue;
      if (nt == "Normal")
        sink.note(t.interp->loc, label(t.interp) + ": the glTF normals are recomputed from the animated points instead");
      tracks.push_back(t);
      animated_nodes.insert(t.sensor);
      animated_nodes.insert(t.interp);
      if (t.pace) animated_nodes.insert(t.pace);
      for (const Route* rr : t.routes) converted_routes.insert(rr);
    }
  }
  // The load start is what a glTF clip does anyway: carried, not lost.
  for (const Route* r : load_starts)
    if (animated_nodes.count(r->to) && !sensor_started.count(r->to)) {
      converted_routes.insert(r);
      animated_nodes.insert(r->from);
    }
  event_started = sensor_started;
  for (const Node* ts : sensor_started)
    if (animated_nodes.count(ts))
      sink.warning(ts->loc, label(ts) + " is started by an event (a sensor or a Script sets its startTime): the glTF "
                                        "animation does not wait for it; it is exported as a clip that starts at 0");
  for (const Node* i : script_driven)
    sink.warning(i->loc, label(i) + " is driven by something other than a TimeSensor (a Script?): its motion is not "
                                    "carried into glTF");
}

// After the nodes are exported: the glTF animations (below: which TimeSensors share one).
void Builder::exportAnimation() {
  std::map<const Node*, std::vector<const AnimTrack*>> by_sensor;
  for (const AnimTrack& t : tracks) by_sensor[t.sensor].push_back(&t);
  // The clips. TimeSensors that run from load play together in a VRML browser: one glTF
  // animation over a common length (Blender and most viewers play one clip), each looping sensor
  // repeated over it. The length is the longest cycle, or the least common multiple of the
  // looping cycles when that is at most kMaxCycles of it. Sensors started by events, and sensors
  // whose targets another from-load sensor also drives, stay clips of their own.
  constexpr int kMaxCycles = 16;  // Unit: cycles of the longest sensor.
  std::vector<std::vector<const Node*>> clips;
  std::vector<const Node*> together;
  std::set<const Node*> together_targets;
  for (const auto& [sensor, list] : by_sensor) {
    if (!(sensor->value("cycleInterval").asTime() > 0)) {
      sink.warning(sensor->loc, label(sensor) + " has cycleInterval <= 0: its animation is not carried");
      continue;
    }
    bool overlaps = false;
    for (const AnimTrack* t : list) overlaps = overlaps || together_targets.count(t->target);
    if (event_started.count(sensor) || overlaps) {
      clips.push_back({sensor});
      continue;
    }
    together.push_back(sensor);
    for (const AnimTrack* t : list) together_targets.insert(t->target);
  }
  if (!together.empty()) clips.insert(clips.begin(), together);
  for (const std::vector<const Node*>& clip : clips) {
    double length = 0;
    for (const Node* sensor : clip) length = std::max(length, sensor->value("cycleInterval").asTime());
    for (int m = 1; m <= kMaxCycles && clip.size() > 1; ++m) {
      bool divides = true;
      for (const Node* sensor : clip) {
        if (!sensor->value("loop").asBool()) continue;
        double r = m * length / sensor->value("cycleInterval").asTime();
        divides = divides && std::fabs(r - std::round(r)) < 1e-6 * r;
      }
      if (divides) {
        length *= m;
        break;
      }
    }
    tinygltf::Animation anim;
    bool loops = false;
    for (const Node* sensor : clip) {
      anim.name += (anim.name.empty() ? "" : "+") + (sensor->def_name.empty() ? std::string("TimeSensor") : sensor->def_name);
      loops = loops || sensor->value("loop").asBool();
    }
    tinygltf::Value::Object extras;
    extras["loop"] = tinygltf::Value(loops);
    extras["cycleInterval"] = tinygltf::Value(length);
    anim.extras = tinygltf::Value(extras);
    for (const Node* sensor : clip) {
      const std::vector<const AnimTrack*>& list = by_sensor[sensor];
      const double cycle = sensor->value("cycleInterval").asTime();
      // A looping sensor in a longer clip plays its cycle again and again up to the clip's length.
      const int repeats = clip.size() > 1 && sensor->value("loop").asBool() ? static_cast<int>(std::ceil(length / cycle - 1e-6)) : 1;
      auto channel = [&](const std::vector<float>& one_times, const std::vector<float>& one_values, int type, int node,
                         const std::string& path) {
        std::vector<float> times, values;
        const std::size_t per_key = one_times.empty() ? 0 : one_values.size() / one_times.size();
        for (int r = 0; r < repeats; ++r)
          for (std::size_t k = 0; k < one_times.size(); ++k) {
            float t = one_times[k] + static_cast<float>(r * cycle);
            if (t > length * (1 + 1e-6)) break;
            // Key times increase strictly (glTF 2.0 section 3.11): a cycle's first key just after
            // the last one of the cycle before (the jump VRML makes at the wrap).
            if (!times.empty() && t <= times.back()) t = std::nextafter(times.back(), 1e30f);
            times.push_back(t);
            values.insert(values.end(), one_values.begin() + static_cast<std::ptrdiff_t>(k * per_key),
                          one_values.begin() + static_cast<std::ptrdiff_t>((k + 1) * per_key));
          }
        int tv = addView(times.data(), times.size() * 4);
        int input = addAccessor(tv, TINYGLTF_COMPONENT_TYPE_FLOAT, times.size(), TINYGLTF_TYPE_SCALAR, {times.front()},
                                {times.back()});
        int ov = addView(values.data(), values.size() * 4);
        std::size_t comps = type == TINYGLTF_TYPE_VEC4 ? 4 : type == TINYGLTF_TYPE_VEC3 ? 3 : 1;
        int output = addAccessor(ov, TINYGLTF_COMPONENT_TYPE_FLOAT, values.size() / comps, type);
        return addLinearChannel(anim, input, output, node, path.c_str());
      };
      // Key times in seconds: the interpolator's key fractions times the cycle (clause 6.50).
      auto timesOf = [&](const Node* interp) {
        std::vector<float> t;
        for (float k : interp->value("key").floats()) t.push_back(static_cast<float>(std::clamp(k, 0.0f, 1.0f) * cycle));
        return t;
      };

      // ---- Transforms: every animated field of one Transform sampled at the union of its keys
      // (denser when a rotation turns about a center, whose folded translation is not linear).
      std::map<const Node*, std::vector<const AnimTrack*>> by_transform;
      for (const AnimTrack* t : list)
        if (t->target->type->name == "Transform") by_transform[t->target].push_back(t);
      for (const auto& by : by_transform) {
        // Named copies, not a structured binding: the lambdas below capture them, which clang 14
        // (the fuzzer's compiler) does not allow for bindings (C++20 P1091 came later there).
        const Node* xf = by.first;
        const std::vector<const AnimTrack*>& xt = by.second;
        auto rec = transforms.find(xf);
        if (rec == transforms.end()) continue;  // not exported (inside a Switch choice not shown, ...)
        std::set<float> keyset;
        bool rotates = false;
        for (const AnimTrack* t : xt) {
          for (float k : t->interp->value("key").floats()) keyset.insert(std::clamp(k, 0.0f, 1.0f));
          rotates = rotates || t->field == "rotation" || t->field == "scaleOrientation";
        }
        Vec3 center = vec3Of(xf->value("center"));
        bool folds = !(center == Vec3{}) && rotates;
        // With a scaleOrientation the Transform is three glTF nodes, and the innermost one holds
        // -SR^-1 C, which these channels do not animate: moving center or scaleOrientation would
        // come out wrong, so those tracks are dropped with a warning (translation, rotation and
        // scale still play).
        if (rec->second.split)
          for (const AnimTrack* t : xt)
            if (t->field == "center" || t->field == "scaleOrientation")
              sink.warning(t->interp->loc, label(t->interp) + " animates the " + t->field + " of a Transform with a "
                                           "scaleOrientation: not carried into glTF (its inner node is not animated)");
        std::vector<float> fr(keyset.begin(), keyset.end());
        if (folds) {  // a key every 1/60 s in between, so that the folded translation follows
          std::set<float> dense(fr.begin(), fr.end());
          int steps = std::max(2, static_cast<int>(std::ceil(cycle * 60)));
          for (int i = 0; i <= steps; ++i) dense.insert(static_cast<float>(i) / static_cast<float>(steps));
          fr.assign(dense.begin(), dense.end());
        }
        auto fieldAt = [&](const std::string& field, float f, const FieldValue& fallback) -> std::vector<float> {
          bool dropped = rec->second.split && (field == "center" || field == "scaleOrientation");
          for (const AnimTrack* t : xt)
            if (t->field == field && !dropped) {
              const auto& key = t->interp->value("key").floats();
              const auto& kv = t->interp->value("keyValue").floats();
              if (t->interp->type->name == "OrientationInterpolator") {
                auto r = interpolateOrientation(key, kv, f);
                return {r[0], r[1], r[2], r[3]};
              }
              return interpolateLinear(key, kv, 3, f);
            }
          return fallback.floats();
        };
        std::vector<float> times, trs, rot, scl;
        bool has_t = false, has_r = false, has_s = false;
        for (const AnimTrack* t : xt) {
          has_t = has_t || t->field == "translation" || t->field == "center" || folds;
          has_r = has_r || t->field == "rotation" || t->field == "scaleOrientation";
          has_s = has_s || t->field == "scale";
        }
        Quat prev;
        bool first = true;
        for (float f : fr) {
          times.push_back(f * static_cast<float>(cycle));
          auto tv = fieldAt("translation", f, xf->value("translation"));
          auto rv = fieldAt("rotation", f, xf->value("rotation"));
          auto sv = fieldAt("scale", f, xf->value("scale"));
          auto cv = fieldAt("center", f, xf->value("center"));
          auto ov = fieldAt("scaleOrientation", f, xf->value("scaleOrientation"));
          Vec3 T(tv[0], tv[1], tv[2]), S(sv[0], sv[1], sv[2]), C(cv[0], cv[1], cv[2]);
          Quat R = q4({rv[0], rv[1], rv[2], rv[3]}), SO = q4({ov[0], ov[1], ov[2], ov[3]});
          Vec3 out_t;
          Quat out_r;
          if (!rec->second.split) {
            out_t = T + C - R.rotate(mul(S, C));
            out_r = R;
          } else {
            out_t = T + C;
            out_r = R * SO;
          }
          out_r = out_r.normalized();
          if (!first && prev.w * out_r.w + prev.x * out_r.x + prev.y * out_r.y + prev.z * out_r.z < 0)
            out_r = {-out_r.w, -out_r.x, -out_r.y, -out_r.z};
          prev = out_r;
          first = false;
          trs.insert(trs.end(), {out_t.x, out_t.y, out_t.z});
          rot.insert(rot.end(), {static_cast<float>(out_r.x), static_cast<float>(out_r.y), static_cast<float>(out_r.z),
                                 static_cast<float>(out_r.w)});
          scl.insert(scl.end(), {S.x, S.y, S.z});
        }
        if (has_t) channel(times, trs, TINYGLTF_TYPE_VEC3, rec->second.outer, "translation");
        if (has_r) channel(times, rot, TINYGLTF_TYPE_VEC4, rec->second.outer, "rotation");
        if (has_s) channel(times, scl, TINYGLTF_TYPE_VEC3, rec->second.split ? rec->second.middle : rec->second.outer, "scale");
      }

      // ---- Materials: colours and transparency through KHR_animation_pointer.
      std::map<const Node*, std::vector<const AnimTrack*>> by_material;
      for (const AnimTrack* t : list)
        if (t->target->type->name == "Material") by_material[t->target].push_back(t);
      for (const auto& [mat, mt] : by_material) {
        auto mi = material_of_vrml.find(mat);
        if (mi == material_of_vrml.end()) continue;
        const AnimTrack* diffuse = nullptr;
        const AnimTrack* emissive = nullptr;
        const AnimTrack* transparency = nullptr;
        for (const AnimTrack* t : mt) {
          if (t->field == "diffuseColor") diffuse = t;
          if (t->field == "emissiveColor") emissive = t;
          if (t->field == "transparency") transparency = t;
        }
        auto pointer = [&](int ch, const std::string& ptr) {
          tinygltf::Value::Object ext;
          ext["pointer"] = tinygltf::Value(ptr);
          anim.channels[static_cast<std::size_t>(ch)].target_path = "pointer";
          anim.channels[static_cast<std::size_t>(ch)].target_node = -1;
          anim.channels[static_cast<std::size_t>(ch)].target_extensions["KHR_animation_pointer"] = tinygltf::Value(ext);
          useExtension("KHR_animation_pointer");
        };
        std::string base = "/materials/" + std::to_string(mi->second);
        if (diffuse || transparency) {
          std::set<float> keyset;
          for (const AnimTrack* t : {diffuse, transparency})
            if (t)
              for (float k : t->interp->value("key").floats()) keyset.insert(std::clamp(k, 0.0f, 1.0f));
          std::vector<float> times, values;
          for (float f : keyset) {
            times.push_back(f * static_cast<float>(cycle));
            auto c = diffuse ? interpolateLinear(diffuse->interp->value("key").floats(), diffuse->interp->value("keyValue").floats(), 3, f)
                             : mat->value("diffuseColor").floats();
            float tr = transparency ? interpolateLinear(transparency->interp->value("key").floats(),
                                                        transparency->interp->value("keyValue").floats(), 1, f)[0]
                                    : mat->value("transparency").asFloat();
            Vec3 lin = srgbToLinear(Vec3{c[0], c[1], c[2]});
            values.insert(values.end(), {lin.x, lin.y, lin.z, 1.0f - tr});
          }
          pointer(channel(times, values, TINYGLTF_TYPE_VEC4, -1, "pointer"), base + "/pbrMetallicRoughness/baseColorFactor");
          if (transparency) model.materials[static_cast<std::size_t>(mi->second)].alphaMode = "BLEND";
        }
        if (emissive) {
          std::vector<float> times = timesOf(emissive->interp);
          std::vector<float> lin = emissive->interp->value("keyValue").floats();
          for (float& c : lin) c = srgbToLinear(c);
          pointer(channel(times, lin, TINYGLTF_TYPE_VEC3, -1, "pointer"),
                  base + "/emissiveFactor");
        }
      }

      // ---- Coordinates: one morph target per key, weights one-hot at each key.
      for (const AnimTrack* t : list) {
        if (t->target->type->name != "Coordinate") continue;
        const auto& key = t->interp->value("key").floats();
        const auto& kv = t->interp->value("keyValue").floats();
        const std::size_t np = t->target->value("point").elementCount();
        if (key.empty() || kv.size() != key.size() * np * 3) {
          // (A key count that divides a different point count was made the base mesh in
          // sceneToGltf; what is left does not divide at all.)
          sink.warning(t->interp->loc, label(t->interp) + " has " + std::to_string(kv.size() / 3) + " key values for " +
                                           std::to_string(key.size()) + " keys, not a whole number of points per key " +
                                           "(clause 6.13): not carried");
          continue;
        }
        std::vector<Vec3> base_pts(np);
        const auto& bp = t->target->value("point").floats();
        for (std::size_t i = 0; i < np; ++i) base_pts[i] = Vec3(bp[3 * i], bp[3 * i + 1], bp[3 * i + 2]);
        std::vector<int> morph_nodes;
        bool used = false;
        for (ShapeRecord& rec : shapes) {
          if (rec.coord != t->target) continue;
          used = true;
          tinygltf::Primitive& prim = model.meshes[static_cast<std::size_t>(rec.mesh)].primitives[0];
          if (!prim.targets.empty()) continue;  // already given targets
          tinygltf::Value::Array names;
          if (rec.points_are_vertices) {
            // Lines and points: the vertices are the points, and there are no normals to move.
            for (std::size_t k = 0; k < key.size(); ++k) {
              std::vector<Vec3> dpos(np);
              for (std::size_t i = 0; i < np; ++i)
                dpos[i] = Vec3(kv[(k * np + i) * 3], kv[(k * np + i) * 3 + 1], kv[(k * np + i) * 3 + 2]) - base_pts[i];
              std::map<std::string, int> target;
              target["POSITION"] = vec3Accessor(dpos, TINYGLTF_TARGET_ARRAY_BUFFER, true);
              prim.targets.push_back(target);
              names.push_back(tinygltf::Value((t->interp->def_name.empty() ? std::string("key") : t->interp->def_name) +
                                              "_" + std::to_string(k)));
              if (report) ++report->morph_targets;
            }
          } else {
          std::vector<Vec3> base_n = rec.tri.corner_vertex.empty() ? rec.tri.normals : posedVertexNormals(*rec.geometry, rec.tri, base_pts);
          for (std::size_t k = 0; k < key.size(); ++k) {
            std::vector<Vec3> pts(np);
            for (std::size_t i = 0; i < np; ++i) pts[i] = Vec3(kv[(k * np + i) * 3], kv[(k * np + i) * 3 + 1], kv[(k * np + i) * 3 + 2]);
            std::vector<Vec3> dpos(rec.tri.positions.size()), dnrm(rec.tri.positions.size());
            for (std::size_t v = 0; v < dpos.size(); ++v)
              if (rec.tri.source_coord[v] < np) dpos[v] = pts[rec.tri.source_coord[v]] - base_pts[rec.tri.source_coord[v]];
            if (!rec.tri.corner_vertex.empty()) {
              std::vector<Vec3> pn = posedVertexNormals(*rec.geometry, rec.tri, pts);
              for (std::size_t v = 0; v < dnrm.size(); ++v) dnrm[v] = pn[v] - base_n[v];
            }
            std::map<std::string, int> target;
            target["POSITION"] = vec3Accessor(dpos, TINYGLTF_TARGET_ARRAY_BUFFER, true);
            // A flat mesh (no NORMAL: the viewer computes each triangle's normal from the
            // animated points) has no normals to move.
            if (!rec.tri.normals.empty()) target["NORMAL"] = vec3Accessor(dnrm, TINYGLTF_TARGET_ARRAY_BUFFER, false);
            prim.targets.push_back(target);
            names.push_back(tinygltf::Value((t->interp->def_name.empty() ? std::string("key") : t->interp->def_name) + "_" +
                                            std::to_string(k)));
            if (report) ++report->morph_targets;
          }
          }
          tinygltf::Mesh& mesh = model.meshes[static_cast<std::size_t>(rec.mesh)];
          tinygltf::Value::Object ex;
          ex["targetNames"] = tinygltf::Value(names);
          mesh.extras = tinygltf::Value(ex);
          mesh.weights.assign(key.size(), 0.0);
          morph_nodes.insert(morph_nodes.end(), rec.nodes.begin(), rec.nodes.end());
        }
        if (morph_nodes.empty()) {
          if (used) {
            sink.warning(t->interp->loc, label(t->interp) + " drives a Coordinate another CoordinateInterpolator already "
                                         "animates: not carried");
            continue;
          }
          sink.warning(t->interp->loc, label(t->interp) + " drives a Coordinate that no exported IndexedFaceSet, "
                                       "IndexedLineSet or PointSet uses: not carried");
          continue;
        }
        // At key k the weights are 1 on target k and 0 elsewhere; LINEAR between two keys mixes the
        // two key shapes exactly as the VRML interpolation does.
        std::vector<float> times, w;
        if (t->pace) {
          // Played at a pace: at each of the pace's keys, and wherever the pace's value crosses
          // one of the interpolator's keys between two of them, the weights of the two key shapes
          // around that value. Both interpolations are linear, so LINEAR between these times is
          // the VRML cascade exactly.
          const auto& pk = t->pace->value("key").floats();
          const auto& pv = t->pace->value("keyValue").floats();
          auto weightsAt = [&](float u) {
            std::size_t at = w.size();
            w.resize(at + key.size(), 0.0f);
            if (!(u > key.front())) {  // (not NaN either)
              w[at] = 1;
              return;
            }
            if (u >= key.back()) {
              w[at + key.size() - 1] = 1;
              return;
            }
            std::size_t j = static_cast<std::size_t>(std::upper_bound(key.begin(), key.end(), u) - key.begin());
            const float a = key[j - 1], b = key[j];
            const float s = b > a ? (u - a) / (b - a) : 1.0f;
            w[at + j - 1] = 1 - s;
            w[at + j] = s;
          };
          for (std::size_t i = 0; i < pk.size() && i < pv.size(); ++i) {
            if (i > 0 && pk[i] > pk[i - 1] && pv[i] != pv[i - 1]) {
              const float lo = std::min(pv[i - 1], pv[i]), hi = std::max(pv[i - 1], pv[i]);
              std::vector<float> cross;
              for (float k : key)
                if (k > lo && k < hi) cross.push_back(k);
              if (pv[i] < pv[i - 1]) std::reverse(cross.begin(), cross.end());
              for (float k : cross) {
                const float f = pk[i - 1] + (k - pv[i - 1]) / (pv[i] - pv[i - 1]) * (pk[i] - pk[i - 1]);
                times.push_back(static_cast<float>(std::clamp(f, 0.0f, 1.0f) * cycle));
                weightsAt(k);
              }
            }
            times.push_back(static_cast<float>(std::clamp(pk[i], 0.0f, 1.0f) * cycle));
            weightsAt(pv[i]);
          }
          if (times.empty()) continue;
        } else {
          times = timesOf(t->interp);
          w.assign(key.size() * key.size(), 0.0f);
          for (std::size_t k = 0; k < key.size(); ++k) w[k * key.size() + k] = 1.0f;
        }
        int ch = channel(times, w, TINYGLTF_TYPE_SCALAR, morph_nodes[0], "weights");
        for (std::size_t n = 1; n < morph_nodes.size(); ++n) {
          tinygltf::AnimationChannel c = anim.channels[static_cast<std::size_t>(ch)];
          c.target_node = morph_nodes[n];
          anim.channels.push_back(c);
        }
      }
    }
    if (anim.channels.empty()) continue;
    if (report) {
      ++report->animations;
      report->channels += anim.channels.size();
    }
    model.animations.push_back(anim);
  }
}

}  // namespace iface::gltf_detail
