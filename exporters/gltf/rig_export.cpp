// Animated faces to glTF: each expression of the rig becomes a morph target (the paper's
// "vertex offsets and indices" map onto glTF's sparse accessors), the composited weight timeline
// a `weights` channel, and rigid changes node rotation/translation/scale channels.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <unordered_map>

#include "exporters/gltf/builder.h"
#include "iface/base/color.h"
#include "iface/rig/keys.h"
#include "iface/rig/morph.h"

namespace iface::gltf_detail {

namespace {

std::vector<double> bounds(const std::vector<Vec3>& v, bool max) {
  Vec3 b = v.empty() ? Vec3{} : v[0];
  for (const Vec3& p : v)
    for (int k = 0; k < 3; ++k) b[k] = max ? std::max(b[k], p[k]) : std::min(b[k], p[k]);
  return {b.x, b.y, b.z};
}

// A morph target accessor: all zeros (no data), sparse (indices + values) or dense, whichever
// is smallest (glTF 2.0 section 3.6.2.3 sparse accessors).
// A normal delta below this in every component changes no shading a viewer can show (an 8-bit
// normal map resolves 1/128; this is a quarter of that). Unit: normal vector components.
constexpr double kNormalDeltaFloor = 1.0 / 512;

int targetAccessor(Builder& b, const std::vector<Vec3>& delta, bool with_bounds, bool& sparse_out) {
  sparse_out = false;
  std::vector<std::uint32_t> nz;
  for (std::size_t i = 0; i < delta.size(); ++i)
    if (!(delta[i] == Vec3{})) nz.push_back(static_cast<std::uint32_t>(i));
  std::vector<double> lo, hi;
  if (with_bounds) {
    lo = bounds(delta, false);
    hi = bounds(delta, true);
  }
  if (nz.empty() && !b.opts.dense_targets) {
    // No bufferView and no sparse: the accessor is all zeros.
    if (with_bounds) lo = hi = {0, 0, 0};
    return b.addAccessor(-1, TINYGLTF_COMPONENT_TYPE_FLOAT, delta.size(), TINYGLTF_TYPE_VEC3, lo, hi);
  }
  bool short_idx = delta.size() <= 65535;
  std::size_t sparse_bytes = nz.size() * ((short_idx ? 2 : 4) + 12);
  // Meshopt compresses whole buffer views; sparse views would compress poorly: keep dense there.
  if (sparse_bytes < delta.size() * 12 && !b.opts.meshopt && !b.opts.dense_targets) {
    std::vector<Vec3> values;
    values.reserve(nz.size());
    for (std::uint32_t i : nz) values.push_back(delta[i]);
    int idx_view;
    if (short_idx) {
      std::vector<std::uint16_t> s(nz.begin(), nz.end());
      idx_view = b.addView(s.data(), s.size() * 2);
    } else {
      idx_view = b.addView(nz.data(), nz.size() * 4);
    }
    int val_view = b.addView(values.data(), values.size() * sizeof(Vec3));
    if (with_bounds) {
      // The bounds are over the whole accessor, zeros included.
      for (int k = 0; k < 3; ++k) {
        lo[static_cast<std::size_t>(k)] = std::min(lo[static_cast<std::size_t>(k)], 0.0);
        hi[static_cast<std::size_t>(k)] = std::max(hi[static_cast<std::size_t>(k)], 0.0);
      }
    }
    int a = b.addAccessor(-1, TINYGLTF_COMPONENT_TYPE_FLOAT, delta.size(), TINYGLTF_TYPE_VEC3, lo, hi);
    auto& acc = b.model.accessors[static_cast<std::size_t>(a)];
    acc.sparse.isSparse = true;
    acc.sparse.count = static_cast<int>(nz.size());
    acc.sparse.indices.bufferView = idx_view;
    acc.sparse.indices.byteOffset = 0;
    acc.sparse.indices.componentType = short_idx ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    acc.sparse.values.bufferView = val_view;
    acc.sparse.values.byteOffset = 0;
    sparse_out = true;
    return a;
  }
  int view = b.addView(delta.data(), delta.size() * sizeof(Vec3), TINYGLTF_TARGET_ARRAY_BUFFER);
  return b.addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, delta.size(), TINYGLTF_TYPE_VEC3, lo, hi);
}

int timesAccessor(Builder& b, const std::vector<float>& t) {
  int view = b.addView(t.data(), t.size() * 4);
  return b.addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, t.size(), TINYGLTF_TYPE_SCALAR, {t.front()}, {t.back()});
}

}  // namespace

int addLinearChannel(tinygltf::Animation& anim, int input, int output, int node, const char* path) {
  tinygltf::AnimationSampler s;
  s.input = input;
  s.output = output;
  s.interpolation = "LINEAR";
  anim.samplers.push_back(s);
  tinygltf::AnimationChannel c;
  c.sampler = static_cast<int>(anim.samplers.size() - 1);
  c.target_node = node;
  c.target_path = path;
  anim.channels.push_back(c);
  return static_cast<int>(anim.channels.size() - 1);
}

}  // namespace iface::gltf_detail

namespace iface {

using namespace gltf_detail;

bool rigToGltf(const FaceRig& rig, const anim::WeightTimeline* tl, const GltfOptions& opts, std::string& out,
               GltfReport* report, DiagnosticSink& sink) {
  GltfBytes bytes;
  bool ok = rigToGltf(rig, tl, opts, bytes, report, sink);
  out = ok ? bytes.joined() : std::string();
  return ok;
}

bool rigToGltf(const FaceRig& rig, const BakedAnimation* baked, const GltfOptions& opts, std::string& out,
               GltfReport* report, DiagnosticSink& sink) {
  GltfBytes bytes;
  bool ok = rigToGltf(rig, baked, opts, bytes, report, sink);
  out = ok ? bytes.joined() : std::string();
  return ok;
}

bool rigToGltf(const FaceRig& rig, const anim::WeightTimeline* tl, const GltfOptions& opts, GltfBytes& out,
               GltfReport* report, DiagnosticSink& sink) {
  std::unique_ptr<BakedAnimation> baked;
  if (tl && tl->frames > 0 && tl->names.size() == rig.expressions().size()) {
    baked = BakedAnimation::make(rig, *tl, opts.tolerance, BakeContent{}, sink);
    if (!baked) return false;
  }
  return rigToGltf(rig, baked.get(), opts, out, report, sink);
}

bool rigToGltf(const FaceRig& rig, const BakedAnimation* baked, const GltfOptions& opts, GltfBytes& out,
               GltfReport* report, DiagnosticSink& sink) {
  Builder b(opts, sink, report);
  b.keep_corner_map = true;
  const Scene& canon = rig.canonicalScene();
  b.exportScene(canon);
  NodeKeys keys = computeNodeKeys(canon);
  const std::size_t ne = rig.expressions().size();

  // Morph targets on every exported mesh whose points the rig moves, one per expression that moves
  // that mesh (docs/gltf.md): the rig's own render meshes and sparse deltas (buildMorphTargets),
  // matched to the exported shapes by the geometry node's key. Both build the triangles from the
  // same node with the same options, so the vertices line up one to one; a count that differs is a
  // bug, reported rather than exported wrong.
  const MorphTargets morph = buildMorphTargets(rig);
  // The largest |weight| each expression reaches in the baked animation (0 without one).
  std::vector<double> peak_weight(ne, 0.0);
  if (baked)
    for (const BakedWeight& w : baked->expression_weights)
      if (w.expression < ne)
        for (float v : w.track.values) peak_weight[w.expression] = std::max(peak_weight[w.expression], static_cast<double>(std::abs(v)));
  std::unordered_map<std::string, const MorphMesh*> morph_of_geometry;
  for (const MorphMesh& mm : morph.meshes) morph_of_geometry.emplace(mm.geometry_key, &mm);
  struct MorphRecord {
    std::uint32_t mesh;
    std::vector<int> nodes;
    bool everything;  // every expression, not only this mesh's
    std::vector<std::uint32_t> targets;  // the expressions of its targets, in order
  };
  std::vector<MorphRecord> morphed;
  for (ShapeRecord& rec : b.shapes) {
    if (!rec.coord || !rec.geometry) continue;
    auto gk = keys.key_of.find(rec.geometry);
    if (gk == keys.key_of.end()) continue;
    auto mi = morph_of_geometry.find(gk->second);
    if (mi == morph_of_geometry.end()) continue;
    const MorphMesh& mm = *mi->second;
    const std::uint32_t m = mm.rig_mesh;
    tinygltf::Primitive& prim = b.model.meshes[static_cast<std::size_t>(rec.mesh)].primitives[0];
    const std::size_t nv = rec.tri.positions.size();
    if (mm.positions.size() != nv || mm.normals.size() != nv) {
      sink.error(rec.geometry->loc, "internal: the morph targets of '" + mm.key + "' have " +
                                        std::to_string(mm.positions.size()) + " vertices, the exported mesh " +
                                        std::to_string(nv));
      return false;
    }
    // The expressions that move or recolour this mesh: its targets (buildMorphTargets, rig order).
    std::vector<std::uint32_t> moving;
    for (const MorphTarget& t : mm.targets) moving.push_back(t.expression);
    if (moving.empty()) continue;
    // COLOR_0 targets (glTF 2.0 section 3.7.2.2 allows them; linear light like the base COLOR_0)
    // when the mesh has colours and some expression changes them. Then every target carries one,
    // zeros where the expression leaves the colours alone: viewers (three.js) expect the same
    // attributes in every target.
    bool color_targets = false;
    for (const MorphTarget& t : mm.targets) color_targets = color_targets || !t.colors.vertices.empty();
    color_targets = color_targets && prim.attributes.count("COLOR_0") && mm.colors.size() == nv;
    if (opts.dense_targets_everywhere) {
      moving.resize(ne);
      for (std::uint32_t e = 0; e < ne; ++e) moving[e] = e;
    }
    // Base normals: the static conversion's (the same normals computation as the rig's posed
    // ones, so unmoved vertices get exactly zero normal deltas).
    std::vector<const MorphTarget*> target_of(ne, nullptr);
    for (const MorphTarget& t : mm.targets) target_of[t.expression] = &t;
    tinygltf::Value::Array names;
    for (std::uint32_t e : moving) {
      // Zeros plus the sparse deltas; targetAccessor stores them sparse or dense. A baked
      // animation drops what its tolerance cannot see (docs/gltf.md): a point delta whose largest
      // component, times the expression's largest weight (at least 1, so that the file stays a
      // faithful rig for a viewer's own weights), is below half the position tolerance; a normal
      // delta whose components, times that weight, are all below kNormalDeltaFloor. Tolerance 0
      // keeps everything.
      const double reach = std::max(1.0, peak_weight[e]);
      const double pos_floor = baked ? 0.5 * baked->positionTolerance() / reach : 0;
      const double nrm_floor = baked && baked->tolerance.position > 0 ? kNormalDeltaFloor / reach : 0;
      auto visible = [](const Vec3& d, double floor) {
        return std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) >= floor;
      };
      std::vector<Vec3> dpos(nv), dnrm(nv), dcol(nv);
      if (const MorphTarget* t = target_of[e]) {
        for (std::size_t k = 0; k < t->positions.vertices.size(); ++k)
          if (visible(t->positions.deltas[k], pos_floor)) dpos[t->positions.vertices[k]] = t->positions.deltas[k];
          else if (report) ++report->dropped_deltas;
        for (std::size_t k = 0; k < t->normals.vertices.size(); ++k)
          if (visible(t->normals.deltas[k], nrm_floor)) dnrm[t->normals.vertices[k]] = t->normals.deltas[k];
          else if (report) ++report->dropped_deltas;
        for (std::size_t k = 0; k < t->colors.vertices.size(); ++k) dcol[t->colors.vertices[k]] = t->colors.deltas[k];
      }
      bool sp = false, sn = false, sc = false;
      std::map<std::string, int> target;
      target["POSITION"] = targetAccessor(b, dpos, true, sp);
      target["NORMAL"] = targetAccessor(b, dnrm, false, sn);
      if (color_targets) {
        target["COLOR_0"] = targetAccessor(b, dcol, false, sc);
        if (report) ++report->color_targets;
      }
      prim.targets.push_back(target);
      names.push_back(tinygltf::Value(rig.expressionNames()[e]));
      if (report) {
        ++report->morph_targets;
        report->sparse_targets += sp ? 1 : 0;
      }
    }
    tinygltf::Mesh& mesh = b.model.meshes[static_cast<std::size_t>(rec.mesh)];
    tinygltf::Value::Object extras;
    extras["targetNames"] = tinygltf::Value(names);
    mesh.extras = tinygltf::Value(extras);
    mesh.weights.assign(moving.size(), 0.0);
    morphed.push_back({m, rec.nodes, opts.dense_targets_everywhere, moving});
  }

  if (baked) {
    tinygltf::Animation anim;
    anim.name = "InterFace";
    if (report) report->frames = baked->frames;
    // The input accessor of each set of keys.
    auto times = [&](const std::vector<std::size_t>& frames) {
      std::vector<float> t;
      for (std::size_t f : frames) t.push_back(baked->times[f]);
      return timesAccessor(b, t);
    };
    auto output = [&](const std::vector<float>& values, std::size_t count, int type) {
      int view = b.addView(values.data(), values.size() * 4);
      return b.addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, count, type);
    };
    // A weights channel per morphing mesh, on the nodes that show it: the weights of the
    // expressions that move it, reduced together (one output shared by its nodes).
    for (const MorphRecord& mr : morphed) {
      const BakedTrack* w = &baked->weights;
      if (!mr.everything)
        for (const BakedMorph& bm : baked->morphs)
          if (bm.mesh == mr.mesh) {
            if (bm.expressions != mr.targets) {
              sink.error({}, "internal: the weights of '" + rig.meshes()[mr.mesh].key + "' do not match its morph targets");
              return false;
            }
            w = &bm.weights;
          }
      int input = times(w->keys);
      int out_acc = output(w->keyValues(), w->keys.size() * w->comps, TINYGLTF_TYPE_SCALAR);
      for (int node : mr.nodes) addLinearChannel(anim, input, out_acc, node, "weights");
      if (report) {
        report->keys_before += baked->frames;
        report->keys_after += w->keys.size();
      }
    }
    // Rigid changes on the glTF nodes of each Transform (docs/gltf.md): without a split, the
    // outer node's translation has the centre folded in; with one, the outer node carries
    // T + C and R x scaleOrientation, the middle one the scale.
    for (const BakedRigid& r : baked->rigid) {
      auto node = keys.by_key.find(rig.transforms()[r.transform].key);
      if (node == keys.by_key.end()) continue;
      auto rec = b.transforms.find(node->second);
      if (rec == b.transforms.end()) continue;
      const TransformRecord& tr = rec->second;
      std::vector<float> translation, rotation;
      for (std::size_t f : r.rotation.keys) {
        const float* q4 = r.rotation.values.data() + 4 * f;
        Quat R{q4[3], q4[0], q4[1], q4[2]};
        Vec3 T;
        if (!tr.split) {
          const float* t3 = r.pivot_translation.values.data() + 3 * f;
          T = {t3[0], t3[1], t3[2]};
        } else {
          const float* t3 = r.translation.values.data() + 3 * f;
          T = Vec3{t3[0], t3[1], t3[2]} + r.center;
          // Right-multiplying by a constant rotation keeps the hemisphere continuity and the
          // spherical interpolation between keys.
          R = (R * r.scale_orientation).normalized();
        }
        translation.insert(translation.end(), {T.x, T.y, T.z});
        rotation.insert(rotation.end(), {static_cast<float>(R.x), static_cast<float>(R.y), static_cast<float>(R.z), static_cast<float>(R.w)});
      }
      const std::size_t n = r.rotation.keys.size();
      int input = times(r.rotation.keys);
      addLinearChannel(anim, input, output(translation, n, TINYGLTF_TYPE_VEC3), tr.outer, "translation");
      addLinearChannel(anim, input, output(rotation, n, TINYGLTF_TYPE_VEC4), tr.outer, "rotation");
      addLinearChannel(anim, input, output(r.scale.keyValues(), n, TINYGLTF_TYPE_VEC3), tr.split ? tr.middle : tr.outer, "scale");
    }
    // Material colour deltas through KHR_animation_pointer (docs/gltf.md): the posed colours at
    // the bake's kept keys, decoded back to linear light (glTF's colour space for these factors).
    // Every glTF material made from the Material without a Color node (with one, the Color node
    // replaces the diffuse colour, clause 6.23, and the base colour factor is white) gets the
    // channel; specularColor has no place in glTF's metallic-roughness model.
    for (const BakedColor& bc : baked->colors) {
      const RigColor& rc = rig.colors()[bc.color];
      if (!rc.is_material || bc.srgb.keys.empty() || !bc.srgb.varies()) continue;
      auto node = keys.by_key.find(rc.node_key);
      if (node == keys.by_key.end()) continue;
      if (rc.field == "specularColor") {
        sink.warning(node->second->loc, "the specularColor of Material '" + rc.node_key +
                                            "' changes, but glTF's metallic-roughness materials have no specular colour: "
                                            "not animated");
        continue;
      }
      std::set<int> materials;
      for (const auto& [app, idx] : b.material_of_appearance)
        if (app.first && app.first->child("material") == node->second) materials.insert(idx);
      if (materials.empty()) continue;
      const std::vector<float> encoded = bc.srgb.keyValues();
      const bool diffuse = rc.field == "diffuseColor";
      for (int mi : materials) {
        const auto& factor = b.model.materials[static_cast<std::size_t>(mi)].pbrMetallicRoughness.baseColorFactor;
        std::vector<float> values;
        for (std::size_t k = 0; k + 2 < encoded.size(); k += 3) {
          values.insert(values.end(), {decodeSrgb(encoded[k]), decodeSrgb(encoded[k + 1]), decodeSrgb(encoded[k + 2])});
          if (diffuse) values.push_back(static_cast<float>(factor[3]));  // alpha: 1 - transparency, unchanged
        }
        const std::size_t n = bc.srgb.keys.size();
        int ch = addLinearChannel(anim, times(bc.srgb.keys), output(values, n, diffuse ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3),
                                  -1, "pointer");
        tinygltf::Value::Object ext;
        ext["pointer"] = tinygltf::Value("/materials/" + std::to_string(mi) +
                                         (diffuse ? "/pbrMetallicRoughness/baseColorFactor" : "/emissiveFactor"));
        auto& c = anim.channels[static_cast<std::size_t>(ch)];
        c.target_node = -1;
        c.target_extensions["KHR_animation_pointer"] = tinygltf::Value(ext);
        b.useExtension("KHR_animation_pointer");
        if (report) ++report->material_channels;
      }
    }
    if (!anim.channels.empty()) {
      if (report) {
        ++report->animations;
        report->channels = anim.channels.size();
      }
      b.model.animations.push_back(anim);
    }
  }
  return b.finish(out);
}

}  // namespace iface
