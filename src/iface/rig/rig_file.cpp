// The rig file (docs/rig-format.md): a small binary container of tagged sections.
#include <nlohmann/json.hpp>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "exporters/vrml/writer.h"
#include "iface/base/color.h"
#include "iface/base/file_io.h"
#include "iface/base/version.h"
#include "iface/rig/keys.h"
#include "iface/rig/rig.h"
#include "parsers/vrml97/parser.h"

namespace iface {

// rig_mesh_section.cpp: the MESH section.
struct RigMeshSection {
  static std::string encode(const FaceRig& rig);
  static bool decode(std::string_view bytes, FaceRig& rig, std::string& error);
};

namespace {

constexpr char kMagic[8] = {'I', 'F', 'R', 'I', 'G', '\0', '\r', '\n'};
constexpr std::uint32_t kVersion = 1;

class Out {
 public:
  void u32(std::uint32_t v) { raw(&v, 4); }
  void u64(std::uint64_t v) { raw(&v, 8); }
  void f32(float v) { raw(&v, 4); }
  void raw(const void* p, std::size_t n) { s.append(static_cast<const char*>(p), n); }
  void vec3(const Vec3& v) {
    f32(v.x);
    f32(v.y);
    f32(v.z);
  }
  std::string s;
};

class In {
 public:
  In(std::string_view d) : d_(d) {}
  bool u32(std::uint32_t& v) { return raw(&v, 4); }
  bool u64(std::uint64_t& v) { return raw(&v, 8); }
  bool f32(float& v) { return raw(&v, 4); }
  bool vec3(Vec3& v) { return f32(v.x) && f32(v.y) && f32(v.z); }
  bool raw(void* p, std::size_t n) {
    if (d_.size() - pos_ < n) return false;
    if (n) std::memcpy(p, d_.data() + pos_, n);  // p may be an empty vector's null data()
    pos_ += n;
    return true;
  }
  std::size_t left() const { return d_.size() - pos_; }
  bool take(std::string_view& out, std::size_t n) {
    if (left() < n) return false;
    out = d_.substr(pos_, n);
    pos_ += n;
    return true;
  }

 private:
  std::string_view d_;
  std::size_t pos_ = 0;
};

// Cap on the points of one mesh, checked before anything is allocated for them (a META that says
// 4e9 would otherwise ask for 48 GB). Unit: points (16 M, a hundred times a dense scanned head).
constexpr std::uint64_t kMaxRigPoints = std::uint64_t{1} << 24;
// Cap on the canonical face's text once inflated: a gzip bomb in SCNE stops here instead of taking
// a gigabyte and a minute in every rig verb. Unit: bytes (256 MiB; a 10,000-vertex head is ~1 MB).
constexpr std::size_t kMaxRigSceneBytes = std::size_t{256} << 20;

// Largest magnitude of a stored offset or change: finite, with room for weighted sums in float.
// Unit: model units (radians for angles).
constexpr float kMaxRigValue = 1e15f;

bool finiteVec(const Vec3& v) {
  return std::fabs(v.x) <= kMaxRigValue && std::fabs(v.y) <= kMaxRigValue && std::fabs(v.z) <= kMaxRigValue;
}

void section(Out& o, const char tag[4], const std::string& payload) {
  o.raw(tag, 4);
  o.u32(0);  // reserved (flags)
  o.u64(payload.size());
  o.s += payload;
}

}  // namespace

std::string FaceRig::toBytes() const { return toBytesWith(canonical_text_); }

std::string FaceRig::toBytesWith(const std::string& canonical_text) const {
  nlohmann::json meta;
  meta["generator"] = kGenerator;
  meta["tolerance"] = tolerance_;
  meta["expressions"] = names_;
  nlohmann::json meshes = nlohmann::json::array();
  for (const RigMesh& m : meshes_)
    meshes.push_back({{"key", m.key}, {"points", m.points.size()}, {"normal", m.is_normal}, {"diagonal", m.diagonal}});
  meta["meshes"] = meshes;
  nlohmann::json transforms = nlohmann::json::array();
  for (const RigTransform& t : transforms_) transforms.push_back({{"key", t.key}});
  meta["transforms"] = transforms;
  nlohmann::json fields = nlohmann::json::array();
  for (const RigField& f : fields_)
    fields.push_back({{"node", f.node_key}, {"field", f.field}, {"type", std::string(fieldTypeName(f.type))}, {"base", f.base}});
  meta["fields"] = fields;
  nlohmann::json colors = nlohmann::json::array();
  for (const RigColor& c : colors_)
    colors.push_back({{"node", c.node_key}, {"field", c.field}, {"count", c.linear.size()}});
  meta["colors"] = colors;

  Out deltas;
  deltas.u32(static_cast<std::uint32_t>(expressions_.size()));
  for (const Expression& e : expressions_) {
    deltas.u32(static_cast<std::uint32_t>(e.meshes.size()));
    for (const MeshDelta& m : e.meshes) {
      deltas.u32(m.mesh);
      deltas.u32(static_cast<std::uint32_t>(m.indices.size()));
      deltas.raw(m.indices.data(), m.indices.size() * 4);
      for (const Vec3& v : m.offsets) deltas.vec3(v);
    }
    deltas.u32(static_cast<std::uint32_t>(e.rigid.size()));
    for (const RigidDelta& r : e.rigid) {
      deltas.u32(r.transform);
      deltas.vec3(r.translation);
      deltas.vec3(r.axis);
      deltas.f32(r.angle);
      deltas.vec3(r.scale_ratio);
    }
    deltas.u32(static_cast<std::uint32_t>(e.fields.size()));
    for (const FieldDelta& f : e.fields) {
      deltas.u32(f.field);
      deltas.u32(static_cast<std::uint32_t>(f.delta.size()));
      deltas.raw(f.delta.data(), f.delta.size() * 4);
    }
  }
  // COLR: the colour deltas (docs/rig-format.md), in linear light.
  Out color_deltas;
  color_deltas.u32(static_cast<std::uint32_t>(expressions_.size()));
  for (const Expression& e : expressions_) {
    color_deltas.u32(static_cast<std::uint32_t>(e.colors.size()));
    for (const ColorDelta& c : e.colors) {
      color_deltas.u32(c.color);
      color_deltas.u32(static_cast<std::uint32_t>(c.indices.size()));
      color_deltas.raw(c.indices.data(), c.indices.size() * 4);
      for (const Vec3& v : c.offsets) color_deltas.vec3(v);
    }
  }
  Out o;
  o.raw(kMagic, 8);
  o.u32(kVersion);
  o.u32(0);  // the section count, set once all are written
  section(o, "META", meta.dump());
  section(o, "SCNE", gzipCompress(canonical_text));
  section(o, "DLTA", deltas.s);
  section(o, "COLR", color_deltas.s);
  section(o, "MESH", RigMeshSection::encode(*this));
  // The integrity check: CRC-32 (zlib; ISO 3309) of every byte before this section. Always last.
  std::uint32_t n_sections = 6;
  std::memcpy(o.s.data() + 12, &n_sections, 4);
  Out crc;
  crc.u32(static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(o.s.data()), static_cast<uInt>(o.s.size()))));
  section(o, "CRC ", crc.s);
  return o.s;
}

namespace {

// A url that names a file relative to the scene (clause 4.5.3): no scheme ("http:", "file:",
// "javascript:"), not absolute.
bool isRelativeFileUrl(const std::string& u) {
  if (u.empty() || u[0] == '/' || u[0] == '#') return false;
  std::size_t colon = u.find(':'), slash = u.find('/');
  return colon == std::string::npos || (slash != std::string::npos && slash < colon);
}

}  // namespace

Result<void> FaceRig::save(const std::string& path) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path to = fs::absolute(fs::path(path), ec).parent_path().lexically_normal();
  if (ec || url_base_dir_.empty() || fs::path(url_base_dir_).lexically_normal() == to)
    return writeFile(path, toBytes());
  DiagnosticSink sink;
  ParseOptions po;
  po.resolve_externprotos = false;
  std::unique_ptr<Scene> scene = parseVrml(canonical_text_, canonical_name_, po, sink);
  if (!scene || sink.hasErrors()) return writeFile(path, toBytes());
  bool changed = false;
  forEachNode(scene->root, true, [&](Node* n) {
    const FieldValue* url = n->get("url");
    if (!url || url->type() != FieldType::MFString) return;
    FieldValue v = *url;
    bool here = false;
    for (std::string& u : v.strings())
      if (isRelativeFileUrl(u)) {
        fs::path target = (fs::path(url_base_dir_) / u).lexically_normal();
        std::string rebased = target.lexically_relative(to).generic_string();
        if (!rebased.empty() && rebased != u) {
          u = rebased;
          here = true;
        }
      }
    if (here) changed = n->set("url", std::move(v)) || changed;
  });
  return writeFile(path, changed ? toBytesWith(writeVrml(*scene)) : toBytes());
}

class RigReader {
 public:
  RigReader(const std::string& name, DiagnosticSink& sink) : file_(internFileName(name)), name_(name), sink_(sink) {}

  bool fail(const std::string& msg) {
    sink_.error({file_, 0, 0}, "rig file: " + msg);
    return false;
  }

  std::unique_ptr<FaceRig> read(std::string_view bytes) {
    auto rig = std::make_unique<FaceRig>();
    if (!parse(bytes, *rig)) return nullptr;
    return rig;
  }

 private:
  bool parse(std::string_view bytes, FaceRig& rig) {
    In in(bytes);
    char magic[8];
    if (!in.raw(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) return fail("not an InterFace rig (bad magic bytes)");
    std::uint32_t version = 0, count = 0;
    if (!in.u32(version) || !in.u32(count)) return fail("truncated header");
    if (version != kVersion)
      return fail("version " + std::to_string(version) + " is not supported (this build reads version " +
                  std::to_string(kVersion) + ")");
    std::string_view meta, scene, deltas, mesh, colors;
    bool checked = false;
    for (std::uint32_t i = 0; i < count; ++i) {
      char tag[4];
      std::uint32_t flags;
      std::uint64_t size;
      std::size_t section_at = bytes.size() - in.left();
      if (!in.raw(tag, 4) || !in.u32(flags) || !in.u64(size)) return fail("truncated section header");
      std::string_view payload;
      if (size > in.left() || !in.take(payload, static_cast<std::size_t>(size))) return fail("truncated section");
      std::string t(tag, 4);
      if (t == "META") meta = payload;
      else if (t == "SCNE") scene = payload;
      else if (t == "DLTA") deltas = payload;
      else if (t == "MESH") mesh = payload;
      else if (t == "COLR") colors = payload;
      else if (t == "CRC ") {
        std::uint32_t want = 0;
        // Its header is not covered by the CRC: its reserved flags must be 0 as written.
        if (payload.size() != 4 || i + 1 != count || flags != 0)
          return fail("the CRC section is damaged (not the last one, not 4 bytes, or flags set)");
        std::memcpy(&want, payload.data(), 4);
        auto got = static_cast<std::uint32_t>(
            crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(section_at)));
        if (got != want) return fail("the file is damaged (its CRC-32 does not match its contents)");
        checked = true;
      }
      // Unknown sections are skipped: later minor additions stay readable.
    }
    if (!checked)
      return fail("the integrity check (a CRC section) is missing: the file is damaged or was written by an older "
                  "build (extract the rig again)");
    if (in.left() != 0) return fail(std::to_string(in.left()) + " bytes after the last section (the file is damaged)");
    if (meta.empty() || scene.empty() || deltas.empty()) return fail("a META, SCNE or DLTA section is missing");
    nlohmann::json j = nlohmann::json::parse(meta, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return fail("META is not valid JSON");
    try {
      rig.tolerance_ = j.at("tolerance").get<double>();
      rig.names_ = j.at("expressions").get<std::vector<std::string>>();
      for (const auto& m : j.at("meshes")) {
        RigMesh rm;
        rm.key = m.at("key").get<std::string>();
        rm.is_normal = m.at("normal").get<bool>();
        rm.diagonal = m.at("diagonal").get<float>();
        // A count, checked before the allocation: not negative, not a fraction, within the cap.
        const auto& points = m.at("points");
        if (!points.is_number_unsigned() || points.get<std::uint64_t>() > kMaxRigPoints)
          return fail("mesh '" + rm.key + "': 'points' must be a whole number from 0 to " +
                      std::to_string(kMaxRigPoints) + " (the points per mesh limit), not " + points.dump());
        if (!std::isfinite(rm.diagonal)) return fail("mesh '" + rm.key + "': 'diagonal' is not a finite number");
        rm.points.resize(points.get<std::size_t>());
        rig.meshes_.push_back(std::move(rm));
      }
      for (const auto& t : j.at("transforms")) {
        RigTransform rt;
        rt.key = t.at("key").get<std::string>();
        rig.transforms_.push_back(rt);
      }
      for (const auto& f : j.at("fields")) {
        RigField rf;
        rf.node_key = f.at("node").get<std::string>();
        rf.field = f.at("field").get<std::string>();
        auto ft = fieldTypeFromName(f.at("type").get<std::string>());
        if (!ft || storageOf(*ft) != Storage::kFloat) return fail("field '" + rf.field + "' has a bad type");
        rf.type = *ft;
        rf.base = f.at("base").get<std::vector<float>>();
        rig.fields_.push_back(std::move(rf));
      }
      // Files written before colour deltas existed have no "colors" (nor COLR).
      if (j.contains("colors"))
        for (const auto& c : j.at("colors")) {
          RigColor rc;
          rc.node_key = c.at("node").get<std::string>();
          rc.field = c.at("field").get<std::string>();
          const auto& n = c.at("count");
          if (!n.is_number_unsigned() || n.get<std::uint64_t>() > kMaxRigPoints)
            return fail("colours '" + rc.node_key + "': 'count' must be a whole number from 0 to " +
                        std::to_string(kMaxRigPoints) + " (the points per mesh limit), not " + n.dump());
          // Allocated once the scene has confirmed the count (bindScene): a META listing many
          // sets of the largest count allocates nothing.
          color_counts_.push_back(n.get<std::size_t>());
          rig.colors_.push_back(std::move(rc));
        }
    } catch (const nlohmann::json::exception& e) {
      return fail(std::string("META is incomplete: ") + e.what());
    }
    Result<std::string> text = gunzip(scene, kMaxRigSceneBytes, "the rig scene limit, a format limit");
    if (!text.ok()) return fail("SCNE: " + text.error());
    rig.canonical_text_ = std::move(*text);
    rig.canonical_name_ = name_ + "#canonical";
    {
      std::error_code ec;
      std::filesystem::path dir = std::filesystem::absolute(std::filesystem::path(name_), ec).parent_path();
      if (!ec) rig.url_base_dir_ = dir.lexically_normal().string();
    }
    if (!mesh.empty()) {
      // The canonical values in binary, checked against META. The scene is still parsed and its
      // keys bound below: a crafted file can name a node of the wrong type in META, and only the
      // scene tells (docs/reliability.md); the binary values must then agree with it.
      std::string error;
      if (!RigMeshSection::decode(mesh, rig, error)) return fail("MESH: " + error);
    }
    DiagnosticSink scene_sink;
    ParseOptions po;
    po.resolve_externprotos = false;
    rig.canonical_ = parseVrml(rig.canonical_text_, name_ + "#canonical", po, scene_sink);
    if (scene_sink.hasErrors()) return fail("the canonical face does not parse: " + formatDiagnostic(scene_sink.diagnostics()[0]));
    if (!bindScene(rig)) return false;
    if (!readDeltas(deltas, rig)) return false;
    if (colors.empty() && !rig.colors_.empty()) return fail("META lists colours but the COLR section is missing");
    return colors.empty() || readColorDeltas(colors, rig);
  }

  // Canonical values come from the scene, found by key.
  bool bindScene(FaceRig& rig) {
    NodeKeys keys = computeNodeKeys(*rig.canonical_);
    for (RigMesh& m : rig.meshes_) {
      auto it = keys.by_key.find(m.key);
      if (it == keys.by_key.end()) return fail("mesh '" + m.key + "' is not in the canonical face");
      const char* want = m.is_normal ? "Normal" : "Coordinate";
      if (!it->second->type->builtin || it->second->type->name != want)
        return fail("mesh '" + m.key + "' names a " + it->second->type->name + " node, not a " + want);
      const auto& f = it->second->value(m.is_normal ? "vector" : "point").floats();
      if (f.size() != m.points.size() * 3)
        return fail("mesh '" + m.key + "' has " + std::to_string(f.size() / 3) + " points, the META says " +
                    std::to_string(m.points.size()));
      for (std::size_t i = 0; i < m.points.size(); ++i) m.points[i] = Vec3(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
    }
    for (RigTransform& t : rig.transforms_) {
      auto it = keys.by_key.find(t.key);
      if (it == keys.by_key.end() || !it->second->type->builtin || it->second->type->name != "Transform")
        return fail("transform '" + t.key + "' is not in the canonical face");
      const Node* n = it->second;
      auto v3 = [&](const char* f) {
        const auto& x = n->value(f).floats();
        return Vec3(x[0], x[1], x[2]);
      };
      auto q4 = [&](const char* f) {
        const auto& x = n->value(f).floats();
        return Quat::fromAxisAngle(x[0], x[1], x[2], x[3]);
      };
      t.translation = v3("translation");
      t.scale = v3("scale");
      t.center = v3("center");
      t.rotation = q4("rotation");
      t.scale_orientation = q4("scaleOrientation");
    }
    for (const RigField& f : rig.fields_) {
      auto it = keys.by_key.find(f.node_key);
      int i = it == keys.by_key.end() ? -1 : it->second->findField(f.field);
      if (i < 0 || it->second->decl(static_cast<std::uint32_t>(i)).type != f.type ||
          it->second->value(f.field).floats().size() != f.base.size())
        return fail("field '" + f.field + "' of '" + f.node_key + "' is not a " + std::string(fieldTypeName(f.type)) +
                    " of " + std::to_string(f.base.size()) + " numbers in the canonical face");
    }
    // Colours: a Color node's `color` or a Material's diffuseColor / emissiveColor / specularColor,
    // of the count META says; the canonical values, decoded to linear light, come from the scene.
    for (std::size_t ci = 0; ci < rig.colors_.size(); ++ci) {
      RigColor& c = rig.colors_[ci];
      auto it = keys.by_key.find(c.node_key);
      const Node* n = it == keys.by_key.end() ? nullptr : it->second;
      const bool is_color = n && n->type->builtin && n->type->name == "Color" && c.field == "color";
      const bool is_material = n && n->type->builtin && n->type->name == "Material" &&
                               (c.field == "diffuseColor" || c.field == "emissiveColor" || c.field == "specularColor");
      if (!is_color && !is_material)
        return fail("colours '" + c.field + "' of '" + c.node_key +
                    "' are not a Color node's colours or a Material colour of the canonical face");
      const auto& f = n->value(c.field).floats();
      if (f.size() != color_counts_[ci] * 3)
        return fail("colours '" + c.field + "' of '" + c.node_key + "' have " + std::to_string(f.size() / 3) +
                    " values in the canonical face, the META says " + std::to_string(color_counts_[ci]));
      c.linear.resize(color_counts_[ci]);
      c.is_material = is_material;
      for (std::size_t i = 0; i < c.linear.size(); ++i) {
        if (!std::isfinite(f[3 * i]) || !std::isfinite(f[3 * i + 1]) || !std::isfinite(f[3 * i + 2]))
          return fail("colours of '" + c.node_key + "': a canonical colour is not a finite number");
        c.linear[i] = decodeSrgb(Vec3(f[3 * i], f[3 * i + 1], f[3 * i + 2]));
      }
      if (is_color) {
        const std::string coord = coordKeyOfColor(keys, n);
        for (std::size_t m = 0; m < rig.meshes_.size() && !coord.empty(); ++m)
          if (rig.meshes_[m].key == coord) c.mesh = static_cast<std::int32_t>(m);
      }
    }
    return true;
  }

  // COLR (docs/rig-format.md): per expression the sparse colour offsets, checked like DLTA.
  bool readColorDeltas(std::string_view bytes, FaceRig& rig) {
    In in(bytes);
    std::uint32_t ne = 0;
    if (!in.u32(ne) || ne != rig.names_.size()) return fail("COLR: the expression count does not match META");
    for (Expression& ex : rig.expressions_) {
      std::uint32_t nc = 0;
      if (!in.u32(nc)) return fail("COLR truncated");
      // Each delta takes at least 8 bytes: a count beyond what is left is a damaged file.
      if (std::uint64_t{nc} * 8 > in.left()) return fail("COLR truncated");
      for (std::uint32_t k = 0; k < nc; ++k) {
        ColorDelta cd;
        std::uint32_t n = 0;
        if (!in.u32(cd.color) || !in.u32(n)) return fail("COLR truncated");
        if (cd.color >= rig.colors_.size()) return fail("COLR: colour set index out of range");
        const std::size_t count = rig.colors_[cd.color].linear.size();
        if (n > count) return fail("COLR: expression '" + ex.name + "' changes more colours than the set has");
        if (static_cast<std::uint64_t>(n) * 16 > in.left()) return fail("COLR truncated");
        cd.indices.resize(n);
        cd.offsets.resize(n);
        if (!in.raw(cd.indices.data(), std::size_t{n} * 4)) return fail("COLR truncated");
        for (Vec3& v : cd.offsets) {
          if (!in.vec3(v)) return fail("COLR truncated");
          if (!finiteVec(v)) return fail("expression '" + ex.name + "': a colour offset is not a finite number within +-1e15");
        }
        for (std::uint32_t i = 0; i < n; ++i)
          if (cd.indices[i] >= count || (i > 0 && cd.indices[i] <= cd.indices[i - 1]))
            return fail("expression '" + ex.name + "': colour indices out of range or not increasing");
        ex.colors.push_back(std::move(cd));
      }
    }
    if (in.left() != 0) return fail("COLR: " + std::to_string(in.left()) + " bytes after the last expression");
    return true;
  }

  bool readDeltas(std::string_view bytes, FaceRig& rig) {
    In in(bytes);
    std::uint32_t ne = 0;
    if (!in.u32(ne) || ne != rig.names_.size()) return fail("DLTA: the expression count does not match META");
    for (std::uint32_t e = 0; e < ne; ++e) {
      Expression ex;
      ex.name = rig.names_[e];
      std::uint32_t nm = 0;
      if (!in.u32(nm)) return fail("DLTA truncated");
      for (std::uint32_t k = 0; k < nm; ++k) {
        MeshDelta md;
        std::uint32_t n = 0;
        if (!in.u32(md.mesh) || !in.u32(n)) return fail("DLTA truncated");
        if (md.mesh >= rig.meshes_.size()) return fail("DLTA: mesh index out of range");
        if (static_cast<std::uint64_t>(n) * 16 > in.left()) return fail("DLTA truncated");
        md.indices.resize(n);
        md.offsets.resize(n);
        if (!in.raw(md.indices.data(), std::size_t{n} * 4)) return fail("DLTA truncated");
        for (Vec3& v : md.offsets) {
          if (!in.vec3(v)) return fail("DLTA truncated");
          if (!finiteVec(v)) return fail("expression '" + ex.name + "': a point offset is not a finite number within +-1e15");
        }
        std::size_t points = rig.meshes_[md.mesh].points.size();
        for (std::uint32_t i = 0; i < n; ++i)
          if (md.indices[i] >= points || (i > 0 && md.indices[i] <= md.indices[i - 1]))
            return fail("expression '" + ex.name + "': vertex indices out of range or not increasing");
        ex.meshes.push_back(std::move(md));
      }
      std::uint32_t nr = 0;
      if (!in.u32(nr)) return fail("DLTA truncated");
      for (std::uint32_t k = 0; k < nr; ++k) {
        RigidDelta r;
        if (!in.u32(r.transform) || !in.vec3(r.translation) || !in.vec3(r.axis) || !in.f32(r.angle) ||
            !in.vec3(r.scale_ratio))
          return fail("DLTA truncated");
        if (r.transform >= rig.transforms_.size()) return fail("DLTA: transform index out of range");
        if (!finiteVec(r.translation) || !finiteVec(r.axis) || !(std::fabs(r.angle) <= kMaxRigValue) ||
            !finiteVec(r.scale_ratio) || !(r.scale_ratio.x > 0 && r.scale_ratio.y > 0 && r.scale_ratio.z > 0))
          return fail("expression '" + ex.name + "': a rigid change is not finite (or a scale ratio is not above 0)");
        ex.rigid.push_back(r);
      }
      std::uint32_t nf = 0;
      if (!in.u32(nf)) return fail("DLTA truncated");
      for (std::uint32_t k = 0; k < nf; ++k) {
        FieldDelta f;
        std::uint32_t n = 0;
        if (!in.u32(f.field) || !in.u32(n)) return fail("DLTA truncated");
        if (f.field >= rig.fields_.size() || n != rig.fields_[f.field].base.size()) return fail("DLTA: bad field delta");
        f.delta.resize(n);
        if (!in.raw(f.delta.data(), std::size_t{n} * 4)) return fail("DLTA truncated");
        for (float x : f.delta)
          if (!(std::fabs(x) <= kMaxRigValue)) return fail("expression '" + ex.name + "': a field change is not finite");
        ex.fields.push_back(std::move(f));
      }
      rig.expressions_.push_back(std::move(ex));
    }
    return true;
  }

  FileId file_;
  std::string name_;
  DiagnosticSink& sink_;
  std::vector<std::size_t> color_counts_;  // META colors[i].count, checked against the scene
};

std::unique_ptr<FaceRig> FaceRig::fromBytes(std::string_view bytes, const std::string& name, DiagnosticSink& sink) {
  RigReader r(name, sink);
  return r.read(bytes);
}

std::unique_ptr<FaceRig> FaceRig::load(const std::string& path, DiagnosticSink& sink) {
  // Cap on the rig file itself. Unit: bytes (1 GiB, the input size cap of every reader).
  Result<std::string> data = readFile(path, kDefaultMaxInputBytes);
  if (!data.ok()) {
    sink.error({internFileName(path), 0, 0}, "cannot read rig: " + data.error());
    return nullptr;
  }
  return fromBytes(*data, path, sink);
}

}  // namespace iface
