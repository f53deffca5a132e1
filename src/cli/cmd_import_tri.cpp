// iface import-tri FILE.tri -o DIR: a FaceGen head as a canonical VRML97 face plus one expression
// face per morph (difference and stat morphs), ready for `iface extract --dir DIR`.
#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <set>

#include "cli/commands.h"
#include "cli/common.h"
#include "exporters/vrml/writer.h"
#include "iface/base/file_io.h"
#include "parsers/tri/tri.h"

namespace iface::cli {

namespace fs = std::filesystem;

namespace {

// Cap on what one import may write, as a multiple of the TRI's size: every morph becomes a whole
// face file, so a small TRI of many empty stat morphs could ask for gigabytes. A FaceGen head
// writes about 35 times its size. Unit: output bytes per input byte (at least kMinOutputBytes).
constexpr std::uint64_t kMaxOutputRatio = 200;
constexpr std::uint64_t kMinOutputBytes = std::uint64_t{1} << 20;  // bytes (1 MiB): small files are never refused

// Moves the finished files from the temporary folder into DIR: DIR itself when it is new (one
// rename), else file by file with order.txt last, so that DIR never holds a half-written import.
bool publish(const fs::path& tmp, const fs::path& dir, const std::vector<std::string>& files) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    fs::rename(tmp, dir, ec);
    if (!ec) return true;
  }
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    std::fprintf(stderr, "iface import-tri: error: %s exists and is not a directory\n", dir.string().c_str());
    return false;
  }
  fs::create_directories(dir, ec);
  fs::remove(dir / "order.txt", ec);  // the old list goes first: no stale list over new files
  for (const std::string& f : files) {
    fs::rename(tmp / f, dir / f, ec);
    if (ec) {
      std::fprintf(stderr, "iface import-tri: error: cannot move %s into %s: %s\n", f.c_str(), dir.string().c_str(),
                   ec.message().c_str());
      return false;
    }
  }
  fs::remove_all(tmp, ec);
  return true;
}

// A file and expression name from a morph name: runs of other characters become one '_'
// ("Expression: Anger" -> Expression_Anger), so names work in action files.
std::string safeName(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c))) out += c;
    else if (!out.empty() && out.back() != '_') out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) out = "m_" + out;
  return out;
}

// The head as one textured IndexedFaceSet (quads and triangles, with texture indices) inside a
// DEF'd Transform.
std::unique_ptr<Scene> headScene(const TriHead& h, const std::vector<Vec3>& points, const std::string& texture,
                                 const std::string& source, const Vec3& neck, const float* rotation = nullptr) {
  auto s = std::make_unique<Scene>();
  s->header_rest = "imported from " + source;
  auto node = [&](const char* type) { return s->newNode(builtinNodeType(type)); };
  Node* coord = node("Coordinate");
  coord->def_name = "HeadCoord";
  std::vector<float> pts;
  pts.reserve(points.size() * 3);
  for (const Vec3& p : points) pts.insert(pts.end(), {p.x, p.y, p.z});
  coord->set("point", FieldValue::ofFloats(FieldType::MFVec3f, std::move(pts)));
  Node* ifs = node("IndexedFaceSet");
  ifs->def_name = "HeadMesh";
  ifs->set("coord", FieldValue::ofNodes(FieldType::SFNode, {coord}));
  std::vector<std::int32_t> ci, ti;
  for (std::size_t i = 0; i < h.triangles.size(); ++i) {
    for (std::int32_t v : h.triangles[i]) ci.push_back(v);
    ci.push_back(-1);
    if (!h.uvs.empty()) {
      for (std::int32_t v : h.triangle_uvs[i]) ti.push_back(v);
      ti.push_back(-1);
    }
  }
  for (std::size_t i = 0; i < h.quads.size(); ++i) {
    for (std::int32_t v : h.quads[i]) ci.push_back(v);
    ci.push_back(-1);
    if (!h.uvs.empty()) {
      for (std::int32_t v : h.quad_uvs[i]) ti.push_back(v);
      ti.push_back(-1);
    }
  }
  ifs->set("coordIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(ci)));
  if (!h.uvs.empty()) {
    Node* tc = node("TextureCoordinate");
    std::vector<float> st;
    for (const auto& uv : h.uvs) st.insert(st.end(), {uv[0], uv[1]});
    tc->set("point", FieldValue::ofFloats(FieldType::MFVec2f, std::move(st)));
    ifs->set("texCoord", FieldValue::ofNodes(FieldType::SFNode, {tc}));
    ifs->set("texCoordIndex", FieldValue::ofInts(FieldType::MFInt32, std::move(ti)));
  }
  ifs->set("creaseAngle", FieldValue::ofFloats(FieldType::SFFloat, {1.2f}));
  Node* mat = node("Material");
  mat->def_name = "Skin";
  mat->set("diffuseColor", FieldValue::ofFloats(FieldType::SFColor, {1, 1, 1}));
  mat->set("specularColor", FieldValue::ofFloats(FieldType::SFColor, {0.1f, 0.1f, 0.1f}));
  Node* app = node("Appearance");
  app->set("material", FieldValue::ofNodes(FieldType::SFNode, {mat}));
  if (!texture.empty()) {
    Node* img = node("ImageTexture");
    img->set("url", FieldValue::ofStrings(FieldType::MFString, {texture}));
    app->set("texture", FieldValue::ofNodes(FieldType::SFNode, {img}));
  }
  Node* shape = node("Shape");
  shape->def_name = "HeadShape";
  shape->set("appearance", FieldValue::ofNodes(FieldType::SFNode, {app}));
  shape->set("geometry", FieldValue::ofNodes(FieldType::SFNode, {ifs}));
  Node* head = node("Transform");
  head->def_name = "Head";
  // The head turns about the neck (clause 6.52 center).
  head->set("center", FieldValue::ofFloats(FieldType::SFVec3f, {neck.x, neck.y, neck.z}));
  if (rotation)
    head->set("rotation", FieldValue::ofFloats(FieldType::SFRotation, {rotation[0], rotation[1], rotation[2], rotation[3]}));
  head->set("children", FieldValue::ofNodes(FieldType::MFNode, {shape}));
  s->root.statements.push_back({Statement::Kind::kNode, head, nullptr, nullptr});
  return s;
}

}  // namespace

int runImportTri(int argc, char** argv) {
  Args args("import-tri", "FILE.tri -o DIR [--texture IMAGE]",
            "Reads a FaceGen TRI head (docs/facegen-tri.md) and writes DIR/canonical.wrl (one textured\n"
            "IndexedFaceSet) and one expression face per morph, DIR/NAME.wrl, with DIR/order.txt listing\n"
            "the morphs in the file's order (difference morphs, then stat morphs). Then\n"
            "'iface extract --dir DIR -o head.rig' makes the rig.",
            {{"--output", "-o", true, false, "DIR", "the directory to write (created)"},
             {"--texture", "", true, false, "IMAGE", "the texture url (default: FILE.jpg/.png beside the TRI file, when "
                                                     "present)"},
             {"--head-rotations", "", true, false, "DEGREES", "also write head_rot_x, head_rot_y and head_rot_z: the "
                                                              "head turned by DEGREES about the neck (rigid expressions)"},
             {"--max-output", "", true, false, "BYTES", "cap on the bytes written (default: 200 times the TRI's size, "
                                                        "at least 1 MiB)"}});
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().size() != 1) return args.usageError("expected one FILE.tri");
  if (!args.has("--output")) return args.usageError("-o DIR is required");
  const std::string in = args.positionals()[0];
  fs::path dir = args.get("--output");
  Result<std::string> bytes = readFile(in);
  if (!bytes.ok()) {
    std::fprintf(stderr, "%s: error: cannot read file: %s\n", in.c_str(), bytes.error().c_str());
    return kExitError;
  }
  DiagnosticSink sink;
  auto head = parseTri(*bytes, in, sink);
  printDiagnostics(sink);
  if (!head) return kExitError;
  std::uint64_t max_output = std::max<std::uint64_t>(kMinOutputBytes, kMaxOutputRatio * bytes->size());
  if (args.has("--max-output")) {
    auto v = parseCount(args.get("--max-output"));
    if (!v || *v == 0) return args.usageError("--max-output needs a positive number of bytes");
    max_output = static_cast<std::uint64_t>(*v);
  }
  std::error_code ec;
  // Everything is written into a fresh folder beside DIR first (a full disk leaves DIR as it was).
  fs::path parent = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
  fs::create_directories(parent, ec);
  std::string tmp_name = (parent / ("." + dir.filename().string() + ".tmp-XXXXXX")).string();
  if (dir.filename().empty() || !mkdtemp(tmp_name.data())) {
    std::fprintf(stderr, "iface import-tri: error: cannot create a folder beside %s: %s\n", dir.string().c_str(),
                 dir.filename().empty() ? "no folder name" : std::strerror(errno));
    return kExitError;
  }
  const fs::path tmp = tmp_name;
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code e;
      if (!p.empty()) fs::remove_all(p, e);
    }
  } cleanup{tmp};
  std::string texture = args.get("--texture");
  if (texture.empty()) {
    for (const char* ext : {".jpg", ".png", ".jpeg"}) {
      fs::path img = fs::path(in).replace_extension(ext);
      if (fs::exists(img, ec)) {
        fs::path abs = fs::weakly_canonical(img, ec);
        fs::path rel = abs.lexically_relative(fs::weakly_canonical(dir, ec));
        texture = rel.empty() ? abs.string() : rel.string();
        break;
      }
    }
  }
  std::string source = fs::path(in).filename().string();
  // The neck: the middle of the bottom of the head's bounding box.
  Vec3 lo = head->vertices.empty() ? Vec3{} : head->vertices[0], hi = lo;
  for (const Vec3& p : head->vertices)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  Vec3 neck((lo.x + hi.x) / 2, lo.y, (lo.z + hi.z) / 2);
  std::optional<double> degrees;
  if (args.has("--head-rotations")) {
    degrees = parseNumber(args.get("--head-rotations"));
    if (!degrees) return args.usageError("--head-rotations needs a number of degrees");
  }
  std::vector<std::string> files;
  std::uint64_t written = 0;
  auto write = [&](const std::string& name, const Scene& s) {
    std::string text = writeVrml(s);
    written += text.size();
    if (written > max_output) {
      std::fprintf(stderr,
                   "iface import-tri: error: %s: the import would write more than %llu bytes (the output size limit, "
                   "%llu times the TRI's size; raise it with --max-output)\n",
                   in.c_str(), static_cast<unsigned long long>(max_output),
                   static_cast<unsigned long long>(kMaxOutputRatio));
      return false;
    }
    Result<void> saved = writeFile((tmp / name).string(), text);
    if (!saved) std::fprintf(stderr, "iface import-tri: error: %s\n", saved.error().c_str());
    files.push_back(name);
    return saved.ok();
  };
  // The whole import's size is known from the first face: every file is that face with other
  // points. Refused before anything is written.
  {
    std::uint64_t faces = 1 + head->morphs.size() + (args.has("--head-rotations") ? 3 : 0);
    std::uint64_t each = writeVrml(*headScene(*head, head->vertices, texture, source, neck)).size();
    if (each * faces > max_output) {
      std::fprintf(stderr,
                   "iface import-tri: error: %s: %llu faces of %llu bytes each would be %llu bytes, more than the output "
                   "size limit of %llu bytes (%llu times the TRI's size; raise it with --max-output)\n",
                   in.c_str(), static_cast<unsigned long long>(faces), static_cast<unsigned long long>(each),
                   static_cast<unsigned long long>(each * faces), static_cast<unsigned long long>(max_output),
                   static_cast<unsigned long long>(kMaxOutputRatio));
      return kExitError;
    }
  }
  if (!write("canonical.wrl", *headScene(*head, head->vertices, texture, source, neck))) return kExitError;
  std::string order;
  std::set<std::string> used;
  Progress progress("import-tri", "morphs", head->morphs.size());
  for (std::size_t m = 0; m < head->morphs.size(); ++m) {
    const TriMorph& morph = head->morphs[m];
    progress.step(m + 1, morph.name);
    // Morph names can repeat after cleaning ("Baring Teeth" and "Baring Teeth "): number them.
    std::string base = safeName(morph.name), name = base;
    for (int n = 2; used.count(name) || name == "canonical"; ++n) name = base + "_" + std::to_string(n);
    used.insert(name);
    std::vector<Vec3> pts = head->vertices;
    for (std::size_t k = 0; k < morph.indices.size(); ++k) pts[morph.indices[k]] = morph.positions[k];
    if (!write(name + ".wrl", *headScene(*head, pts, texture, source + " morph " + morph.name, neck)))
      return kExitError;
    order += name + "\n";
  }
  if (degrees) {
    const float angle = static_cast<float>(*degrees * 3.14159265358979 / 180.0);
    const char* names[3] = {"head_rot_x", "head_rot_y", "head_rot_z"};
    for (int a = 0; a < 3; ++a) {
      float rot[4] = {a == 0 ? 1.0f : 0.0f, a == 1 ? 1.0f : 0.0f, a == 2 ? 1.0f : 0.0f, angle};
      if (!write(std::string(names[a]) + ".wrl",
                 *headScene(*head, head->vertices, texture, source + " turned about the neck", neck, rot)))
        return kExitError;
      order += std::string(names[a]) + "\n";
    }
  }
  if (Result<void> saved = writeFile((tmp / "order.txt").string(), order); !saved) {
    std::fprintf(stderr, "iface import-tri: error: %s\n", saved.error().c_str());
    return kExitError;
  }
  files.push_back("order.txt");
  if (!publish(tmp, dir, files)) return kExitError;
  std::fprintf(stderr, "iface import-tri: %zu vertices, %zu triangles, %zu quads, %zu morphs (%zu difference, %zu stat) -> %s\n",
               head->vertices.size(), head->triangles.size(), head->quads.size(), head->morphs.size(),
               head->difference_morphs, head->morphs.size() - head->difference_morphs, dir.string().c_str());
  return kExitOk;
}

}  // namespace iface::cli
