// Python bindings (pybind11; docs/python.md): VRML97 parsing and checking with diagnostics, scene
// walking, the face rig (extract, load, save, pose), the animator's runtime and baking to .glb and
// .wrl bytes. Arrays go in and out as numpy arrays. Errors become iface.Error (a ValueError) whose
// message is the diagnostics, one `FILE:LINE:COL: error: MESSAGE` per line.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "exporters/vrml/bake.h"
#include "exporters/vrml/writer.h"
#include "iface/anim/runtime.h"
#include "iface/anim/timeline.h"
#include "iface/base/resolver.h"
#include "iface/base/version.h"
#include "iface/geom/flatten.h"
#include "iface/rig/morph.h"
#include "iface/rig/rig.h"
#include "iface/scene/expand.h"
#include "parsers/anim/load.h"
#include "parsers/vrml97/parser.h"
#ifdef IFACE_HAVE_GLTF
#include "exporters/gltf/gltf.h"
#endif

namespace py = pybind11;

namespace iface::python {
namespace {

// Python's exception type for every reported failure (created in the module body).
PyObject* g_error = nullptr;

[[noreturn]] void raise(const std::string& message) {
  PyErr_SetString(g_error, message.c_str());
  throw py::error_already_set();
}
[[noreturn]] void raise(const std::string& what, const DiagnosticSink& sink) {
  std::string all = sink.formatAll();
  raise(all.empty() ? what : what + ":\n" + all);
}

const char* severityName(Severity s) {
  switch (s) {
    case Severity::kError: return "error";
    case Severity::kWarning: return "warning";
    case Severity::kNote: return "note";
  }
  return "error";
}

struct PyDiagnostic {
  std::string severity, file, message, text;
  std::uint32_t line = 0, col = 0;
};

std::vector<PyDiagnostic> diagnosticsOf(const DiagnosticSink& sink) {
  std::vector<PyDiagnostic> out;
  for (const Diagnostic& d : sink.diagnostics())
    out.push_back({severityName(d.severity), fileName(d.loc.file), d.message, formatDiagnostic(d), d.loc.line, d.loc.col});
  return out;
}

// A parsed scene and what the parse reported. Nodes keep their scene alive.
struct PyScene {
  std::unique_ptr<Scene> scene;
  std::vector<PyDiagnostic> diagnostics;
  bool ok = true;
};

struct PyNode {
  std::shared_ptr<PyScene> owner;
  const Node* node = nullptr;
};

// Elements per value of a float-stored field type (MFVec3f: 3). 1 for scalars.
std::size_t widthOf(FieldType t) {
  switch (t) {
    case FieldType::SFVec2f:
    case FieldType::MFVec2f: return 2;
    case FieldType::SFVec3f:
    case FieldType::MFVec3f:
    case FieldType::SFColor:
    case FieldType::MFColor: return 3;
    case FieldType::SFRotation:
    case FieldType::MFRotation: return 4;
    default: return 1;
  }
}

bool isMulti(FieldType t) { return fieldTypeName(t)[0] == 'M'; }

template <typename T>
py::array_t<T> array2d(const std::vector<T>& v, std::size_t width) {
  py::array_t<T> a({static_cast<py::ssize_t>(width ? v.size() / width : 0), static_cast<py::ssize_t>(width)});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}
template <typename T>
py::array_t<T> array1d(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// A field value as Python: numbers as numpy arrays (MF: one row per value), SFFloat/SFTime/SFInt32/
// SFBool as scalars, strings as str or list, nodes as Node or list of Node.
py::object toPython(const std::shared_ptr<PyScene>& owner, const FieldValue& v) {
  const FieldType t = v.type();
  switch (v.storage()) {
    case Storage::kFloat:
      if (t == FieldType::SFFloat) return py::float_(v.floats().empty() ? 0.0f : v.floats()[0]);
      if (t == FieldType::MFFloat) return array1d(v.floats());
      if (isMulti(t)) return array2d(v.floats(), widthOf(t));
      return array1d(v.floats());
    case Storage::kDouble:
      if (t == FieldType::SFTime) return py::float_(v.doubles().empty() ? 0.0 : v.doubles()[0]);
      return array1d(v.doubles());
    case Storage::kInt:
      if (t == FieldType::SFBool) return py::bool_(!v.ints().empty() && v.ints()[0] != 0);
      if (t == FieldType::SFInt32) return py::int_(v.ints().empty() ? 0 : v.ints()[0]);
      return array1d(v.ints());
    case Storage::kString:
      if (t == FieldType::SFString) return py::str(v.strings().empty() ? std::string() : v.strings()[0]);
      return py::cast(v.strings());
    case Storage::kNode: {
      if (t == FieldType::SFNode) {
        const Node* n = v.nodes().empty() ? nullptr : v.nodes()[0];
        return n ? py::cast(PyNode{owner, n}) : py::none();
      }
      py::list l;
      for (const Node* n : v.nodes())
        if (n) l.append(py::cast(PyNode{owner, n}));
      return l;
    }
  }
  return py::none();
}

// Urls of a parsed scene are read from the file system, confined to `root` when it is given.
std::shared_ptr<Resolver> fileResolver(const std::string& root) {
  ResolverOptions ro;
  ro.root = root;
  return std::make_shared<FileResolver>(std::move(ro));
}

std::shared_ptr<PyScene> parse(const std::string& text, const std::string& name, bool externprotos,
                               bool inlines, const std::string& root) {
  auto s = std::make_shared<PyScene>();
  DiagnosticSink sink;
  ParseOptions po;
  po.resolve_externprotos = externprotos;
  po.load_inlines = inlines;
  po.resolver = fileResolver(root);
  s->scene = parseVrml(text, name, po, sink);
  s->diagnostics = diagnosticsOf(sink);
  s->ok = !sink.hasErrors();
  return s;
}

std::shared_ptr<PyScene> parseFile(const std::string& path, bool externprotos, bool inlines, const std::string& root) {
  auto s = std::make_shared<PyScene>();
  DiagnosticSink sink;
  ParseOptions po;
  po.resolve_externprotos = externprotos;
  po.load_inlines = inlines;
  po.resolver = fileResolver(root);
  s->scene = parseVrmlFile(path, po, sink);
  s->diagnostics = diagnosticsOf(sink);
  s->ok = !sink.hasErrors() && s->scene;
  if (!s->scene) raise("cannot parse " + path, sink);
  return s;
}

py::array_t<float> matrixOf(const Mat4& m) {
  // Row-major for numpy (Mat4 is column-major, m[col * 4 + row]), so that world @ [x, y, z, 1]
  // transforms a point.
  py::array_t<float> a({4, 4});
  auto r = a.mutable_unchecked<2>();
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) r(row, col) = m.m[static_cast<std::size_t>(col * 4 + row)];
  return a;
}

// Weights from Python: a sequence/array of floats, one per expression (fewer: the rest are 0), or
// a dict of name -> weight.
std::vector<float> weightsFrom(const FaceRig& rig, const py::object& w) {
  std::vector<float> out(rig.expressionNames().size(), 0.0f);
  if (py::isinstance<py::dict>(w)) {
    for (auto item : w.cast<py::dict>()) {
      std::string name = py::str(item.first);
      int i = rig.find(name);
      if (i < 0) raise("unknown expression '" + name + "'");
      out[static_cast<std::size_t>(i)] = item.second.cast<float>();
    }
    return out;
  }
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(w);
  if (!a || a.ndim() != 1) raise("weights must be a 1-D array (one per expression) or a dict");
  if (static_cast<std::size_t>(a.size()) > out.size())
    raise("weights has " + std::to_string(a.size()) + " entries; the rig has " + std::to_string(out.size()) +
          " expressions");
  std::copy(a.data(), a.data() + a.size(), out.begin());
  return out;
}

py::dict posedToPython(const FaceRig& rig, const PosedRig& p) {
  py::dict d;
  py::list points;
  for (const auto& pts : p.points) {
    py::array_t<float> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}});
    auto r = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (int k = 0; k < 3; ++k) r(static_cast<py::ssize_t>(i), k) = pts[i][k];
    points.append(a);
  }
  d["points"] = points;
  const py::ssize_t nt = static_cast<py::ssize_t>(p.transforms.size());
  py::array_t<float> tr({nt, py::ssize_t{3}}), rot({nt, py::ssize_t{4}}), sc({nt, py::ssize_t{3}});
  auto t = tr.mutable_unchecked<2>();
  auto r = rot.mutable_unchecked<2>();
  auto s = sc.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < nt; ++i) {
    const RigTransform& x = p.transforms[static_cast<std::size_t>(i)];
    double ax, ay, az, angle;
    x.rotation.toAxisAngle(ax, ay, az, angle);
    for (int k = 0; k < 3; ++k) {
      t(i, k) = x.translation[k];
      s(i, k) = x.scale[k];
    }
    r(i, 0) = static_cast<float>(ax);
    r(i, 1) = static_cast<float>(ay);
    r(i, 2) = static_cast<float>(az);
    r(i, 3) = static_cast<float>(angle);
  }
  d["translations"] = tr;
  d["rotations"] = rot;  // axis x, y, z and angle (radians), as VRML's SFRotation
  d["scales"] = sc;
  py::list fields;
  for (const auto& f : p.fields) fields.append(array1d(f));
  d["fields"] = fields;
  // Colour sets (FaceRig::colors()): linear light, unclamped, n x 3 each.
  py::list colors;
  for (const auto& cs : p.colors) {
    py::array_t<float> a({static_cast<py::ssize_t>(cs.size()), py::ssize_t{3}});
    auto out = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < cs.size(); ++i)
      for (int k = 0; k < 3; ++k) out(static_cast<py::ssize_t>(i), k) = cs[i][k];
    colors.append(a);
  }
  d["colors"] = colors;
  (void)rig;
  return d;
}

// A loaded animation: the expression table, the compiled actions and (optionally) a script.
struct PyAnimation {
  std::vector<std::string> names;
  anim::ExpressionTable table;
  std::shared_ptr<anim::ActionLibrary> library;
  std::optional<anim::Script> script;
};

std::vector<std::string> namesFrom(const py::object& rig_or_names) {
  if (py::isinstance<FaceRig>(rig_or_names)) return rig_or_names.cast<const FaceRig&>().expressionNames();
  return rig_or_names.cast<std::vector<std::string>>();
}

// Texts in: each item is a str (named "<expressions N>", ...) or a (name, text) pair.
std::vector<std::pair<std::string, std::string>> textsFrom(const py::object& o, const char* kind) {
  std::vector<std::pair<std::string, std::string>> out;
  if (o.is_none()) return out;
  if (py::isinstance<py::str>(o)) {
    out.emplace_back(std::string("<") + kind + ">", o.cast<std::string>());
    return out;
  }
  std::size_t i = 0;
  for (auto item : o) {
    ++i;
    if (py::isinstance<py::str>(item))
      out.emplace_back(std::string("<") + kind + " " + std::to_string(i) + ">", item.cast<std::string>());
    else
      out.push_back(item.cast<std::pair<std::string, std::string>>());
  }
  return out;
}

std::shared_ptr<PyAnimation> loadAnimationTexts(const py::object& rig_or_names, const py::object& expressions,
                                                const py::object& actions, const py::object& script) {
  auto a = std::make_shared<PyAnimation>();
  a->names = namesFrom(rig_or_names);
  a->table = anim::ExpressionTable(a->names);
  DiagnosticSink sink;
  bool ok = true;
  for (const auto& [name, text] : textsFrom(expressions, "expressions"))
    ok = anim::loadExpressions(text, name, a->table, sink) && ok;
  a->library = std::make_shared<anim::ActionLibrary>(a->table);
  for (const auto& [name, text] : textsFrom(actions, "actions"))
    ok = anim::loadActions(text, name, a->table, *a->library, sink) && ok;
  if (!ok) raise("the animation does not load", sink);
  auto scripts = textsFrom(script, "script");
  if (scripts.size() > 1) raise("one script at most");
  if (!scripts.empty()) {
    a->script = anim::loadScript(scripts[0].second, scripts[0].first, *a->library, sink);
    if (!a->script) raise("the script does not load", sink);
  }
  return a;
}

std::shared_ptr<PyAnimation> loadAnimationFiles(const py::object& rig_or_names, const std::vector<std::string>& expressions,
                                                const std::vector<std::string>& actions, const std::string& script) {
  anim::AnimationFiles files{expressions, actions, script};
  DiagnosticSink sink;
  auto loaded = anim::loadAnimation(namesFrom(rig_or_names), files, sink);
  if (!loaded) raise("the animation does not load", sink);
  auto a = std::make_shared<PyAnimation>();
  a->names = namesFrom(rig_or_names);
  a->table = std::move(loaded->expressions);
  a->library = std::const_pointer_cast<anim::ActionLibrary>(loaded->library);
  a->script = std::move(loaded->script);
  return a;
}

// A weight timeline from a (frames, expressions) array.
anim::WeightTimeline timelineFrom(const FaceRig& rig, const py::object& weights, double fps) {
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(weights);
  if (!a || a.ndim() != 2) raise("weights must be a 2-D array: one row per frame, one column per expression");
  if (static_cast<std::size_t>(a.shape(1)) != rig.expressionNames().size())
    raise("weights has " + std::to_string(a.shape(1)) + " columns; the rig has " +
          std::to_string(rig.expressionNames().size()) + " expressions");
  if (!(fps > 0)) raise("fps must be > 0");
  anim::WeightTimeline tl;
  tl.names = rig.expressionNames();
  tl.fps = fps;
  tl.frames = static_cast<std::size_t>(a.shape(0));
  tl.weights.assign(a.data(), a.data() + a.size());
  return tl;
}

py::array_t<float> timelineArray(const anim::WeightTimeline& tl) {
  py::array_t<float> a({static_cast<py::ssize_t>(tl.frames), static_cast<py::ssize_t>(tl.names.size())});
  std::copy(tl.weights.begin(), tl.weights.end(), a.mutable_data());
  return a;
}

}  // namespace
}  // namespace iface::python

PYBIND11_MODULE(iface, m) {
  using namespace iface;
  using namespace iface::python;
  m.doc() = "InterFace: real-time facial animation on VRML97 (Wey & Zuffo 2000)";
  m.attr("__version__") = kVersionString;
  static py::exception<std::runtime_error> error(m, "Error", PyExc_ValueError);
  g_error = error.ptr();

  py::class_<PyDiagnostic>(m, "Diagnostic", "One problem a reader reported, with its place.")
      .def_readonly("severity", &PyDiagnostic::severity, "'error', 'warning' or 'note'")
      .def_readonly("file", &PyDiagnostic::file)
      .def_readonly("line", &PyDiagnostic::line, "1-based; 0 when the problem has no line")
      .def_readonly("col", &PyDiagnostic::col, "1-based, in UTF-8 code points")
      .def_readonly("message", &PyDiagnostic::message)
      .def("__str__", [](const PyDiagnostic& d) { return d.text; })
      .def("__repr__", [](const PyDiagnostic& d) { return "<Diagnostic " + d.text + ">"; });

  py::class_<PyNode>(m, "Node", "A VRML97 node of a parsed scene.")
      .def_property_readonly("type", [](const PyNode& n) { return n.node->type ? n.node->type->name : std::string(); })
      .def_property_readonly("name", [](const PyNode& n) { return n.node->def_name; }, "the DEF name, or ''")
      .def_property_readonly("line", [](const PyNode& n) { return n.node->loc.line; })
      .def_property_readonly("col", [](const PyNode& n) { return n.node->loc.col; })
      .def_property_readonly("fields",
                             [](const PyNode& n) {
                               std::vector<std::string> names;
                               for (std::uint32_t i = 0; i < n.node->interfaceSize(); ++i) {
                                 const FieldDecl& d = n.node->decl(i);
                                 if (d.access == Access::kField || d.access == Access::kExposedField) names.push_back(d.name);
                               }
                               return names;
                             },
                             "the names of the node's fields (events left out)")
      .def("__getitem__",
           [](const PyNode& n, const std::string& field) {
             int i = n.node->findField(field);
             if (i < 0 || (n.node->decl(static_cast<std::uint32_t>(i)).access != Access::kField &&
                           n.node->decl(static_cast<std::uint32_t>(i)).access != Access::kExposedField))
               throw py::key_error(n.node->type->name + " has no field '" + field + "'");
             return toPython(n.owner, n.node->value(field));
           },
           "the field's value (written, else the default); KeyError for a field the node type does not have")
      .def("__contains__", [](const PyNode& n, const std::string& field) { return n.node->findField(field) >= 0; })
      .def("__repr__", [](const PyNode& n) {
        std::string s = "<Node " + (n.node->type ? n.node->type->name : std::string("?"));
        if (!n.node->def_name.empty()) s += " DEF " + n.node->def_name;
        return s + " at " + fileName(n.node->loc.file) + ":" + std::to_string(n.node->loc.line) + ">";
      });

  py::class_<PyScene, std::shared_ptr<PyScene>>(m, "Scene", "A parsed VRML97 file.")
      .def_readonly("diagnostics", &PyScene::diagnostics)
      .def_readonly("ok", &PyScene::ok, "no errors were reported")
      .def_property_readonly("node_count", [](const PyScene& s) { return s.scene->nodeCount(); })
      .def_property_readonly("roots",
                             [](const std::shared_ptr<PyScene>& s) {
                               std::vector<PyNode> out;
                               for (const Node* n : s->scene->root.rootNodes()) out.push_back({s, n});
                               return out;
                             })
      .def("find",
           [](const std::shared_ptr<PyScene>& s, const std::string& def) -> py::object {
             const Node* found = nullptr;
             forEachNode(s->scene->root, false, [&](Node* n) {
               if (!found && n->def_name == def) found = n;
             });
             if (!found) return py::none();
             return py::cast(PyNode{s, found});
           },
           py::arg("def_name"), "the first node with this DEF name, or None")
      .def("walk",
           [](const std::shared_ptr<PyScene>& s) {
             // PROTO instances expanded, then every Shape with its world matrix (clause 4.4.3).
             auto expanded = std::make_shared<PyScene>();
             DiagnosticSink sink;
             expanded->scene = expandPrototypes(*s->scene, sink);
             if (!expanded->scene) raise("the PROTO instances do not expand", sink);
             py::list out;
             for (const DrawItem& d : flattenScene(*expanded->scene)) {
               py::dict item;
               item["shape"] = PyNode{expanded, d.shape};
               item["geometry"] = d.geometry ? py::cast(PyNode{expanded, d.geometry}) : py::none();
               item["world"] = matrixOf(d.world);
               py::list anc;
               for (const Node* a : d.ancestors) anc.append(py::cast(PyNode{expanded, a}));
               item["ancestors"] = anc;
               out.append(item);
             }
             return out;
           },
           "every Shape drawn, in document order: dicts of shape, geometry, world (4x4, row-major) and ancestors")
      .def(
          "nodes",
          [](const std::shared_ptr<PyScene>& s, const std::string& type) {
            std::vector<PyNode> out;
            forEachNode(s->scene->root, false, [&](Node* n) {
              if (type.empty() || (n->type && n->type->name == type)) out.push_back({s, n});
            });
            return out;
          },
          py::arg("type") = "", "every node (of one type, when given), each once, depth first in document order")
      .def("to_vrml", [](const PyScene& s) { return writeVrml(*s.scene); }, "the canonical VRML97 text");

  m.def("parse", &parse, py::arg("text"), py::arg("name") = "<string>", py::arg("externprotos") = false,
        py::arg("inlines") = false, py::arg("root") = "",
        "Parses VRML97 text. Always returns a Scene; scene.ok and scene.diagnostics say whether it is valid.");
  m.def("parse_file", &parseFile, py::arg("path"), py::arg("externprotos") = true, py::arg("inlines") = false,
        py::arg("root") = "", "Reads (gzip or not) and parses a VRML97 file.");
  m.def(
      "check",
      [](const std::string& text, const std::string& name) { return parse(text, name, false, false, "")->diagnostics; },
      py::arg("text"), py::arg("name") = "<string>", "The diagnostics of a VRML97 text (empty: valid).");

  py::class_<FaceRig>(m, "Rig", "A face rig: canonical face + sparse offsets and rigid changes per expression.")
      .def_static(
          "extract",
          [](const std::shared_ptr<PyScene>& canonical, const std::vector<std::pair<std::string, std::shared_ptr<PyScene>>>& expressions,
             double tolerance) {
            std::vector<std::string> names;
            std::vector<const Scene*> scenes;
            for (const auto& [name, s] : expressions) {
              names.push_back(name);
              scenes.push_back(s->scene.get());
            }
            ExtractOptions eo;
            eo.tolerance = tolerance;
            DiagnosticSink sink;
            auto rig = FaceRig::extract(*canonical->scene, names, scenes, eo, sink);
            if (!rig) raise("extraction failed", sink);
            return rig;
          },
          py::arg("canonical"), py::arg("expressions"), py::arg("tolerance") = 1e-6,
          "From a canonical Scene and (name, Scene) pairs of expression faces (paper section 3).")
      .def_static(
          "load",
          [](const std::string& path) {
            DiagnosticSink sink;
            auto rig = FaceRig::load(path, sink);
            if (!rig) raise("cannot load " + path, sink);
            return rig;
          },
          py::arg("path"))
      .def_static(
          "from_bytes",
          [](const py::bytes& b, const std::string& name) {
            DiagnosticSink sink;
            auto rig = FaceRig::fromBytes(std::string(b), name, sink);
            if (!rig) raise("cannot read the rig", sink);
            return rig;
          },
          py::arg("data"), py::arg("name") = "<bytes>")
      .def("to_bytes", [](const FaceRig& r) { return py::bytes(r.toBytes()); })
      .def("save",
           [](const FaceRig& r, const std::string& path) {
             if (Result<void> saved = r.save(path); !saved) raise(saved.error());
           })
      .def_property_readonly("expression_names", &FaceRig::expressionNames)
      .def_property_readonly("mesh_keys",
                             [](const FaceRig& r) {
                               std::vector<std::string> k;
                               for (const RigMesh& mm : r.meshes()) k.push_back(mm.key);
                               return k;
                             })
      .def_property_readonly("transform_keys",
                             [](const FaceRig& r) {
                               std::vector<std::string> k;
                               for (const RigTransform& t : r.transforms()) k.push_back(t.key);
                               return k;
                             })
      .def("find", &FaceRig::find, py::arg("name"), "an expression's index, or -1")
      .def(
          "offsets",
          [](const FaceRig& r, const std::string& expression, std::uint32_t mesh) {
            int e = r.find(expression);
            if (e < 0) raise("unknown expression '" + expression + "'");
            std::vector<std::int64_t> idx;
            std::vector<float> off;
            for (const MeshDelta& md : r.expressions()[static_cast<std::size_t>(e)].meshes)
              if (md.mesh == mesh)
                for (std::size_t k = 0; k < md.indices.size(); ++k) {
                  idx.push_back(md.indices[k]);
                  for (int c = 0; c < 3; ++c) off.push_back(md.offsets[k][c]);
                }
            return py::make_tuple(array1d(idx), array2d(off, 3));
          },
          py::arg("expression"), py::arg("mesh") = 0,
          "(indices, offsets): the sparse vertex offsets of an expression on one mesh, at weight 1")
      .def("weights",
           [](const FaceRig& r, const py::dict& named) { return array1d(weightsFrom(r, named)); },
           py::arg("named"), "a weight array from {name: weight}")
      .def(
          "pose",
          [](const FaceRig& r, const py::object& weights) {
            PosedRig p;
            r.pose(weightsFrom(r, weights), p);
            return posedToPython(r, p);
          },
          py::arg("weights"),
          "The face in a pose: dict of points (one (N, 3) array per mesh), translations, rotations (axis-angle), "
          "scales and fields")
      .def(
          "morph_targets",
          [](const FaceRig& r) {
            // Render meshes with sparse deltas per expression (morph.h), as numpy arrays.
            MorphTargets mt = buildMorphTargets(r);
            auto vec3s = [](const std::vector<Vec3>& v) {
              std::vector<float> f;
              f.reserve(v.size() * 3);
              for (const Vec3& x : v) f.insert(f.end(), {x.x, x.y, x.z});
              return array2d(f, 3);
            };
            py::list meshes;
            for (const MorphMesh& mm : mt.meshes) {
              py::dict d;
              d["key"] = mm.key;
              d["rig_mesh"] = mm.rig_mesh;
              py::array_t<float> world({4, 4});
              auto w = world.mutable_unchecked<2>();
              for (int row = 0; row < 4; ++row)
                for (int col = 0; col < 4; ++col) w(row, col) = mm.world[static_cast<std::size_t>(col * 4 + row)];
              d["world"] = world;
              d["positions"] = vec3s(mm.positions);
              d["normals"] = vec3s(mm.normals);
              std::vector<float> uv;
              for (const auto& t : mm.texcoords) uv.insert(uv.end(), {t[0], t[1]});
              d["texcoords"] = array2d(uv, 2);
              d["indices"] = array2d(mm.indices, 3);
              d["source_point"] = array1d(mm.source_point);
              py::list targets;
              for (const MorphTarget& t : mm.targets) {
                py::dict td;
                td["expression"] = mt.names[t.expression];
                td["position_vertices"] = array1d(t.positions.vertices);
                td["position_deltas"] = vec3s(t.positions.deltas);
                td["normal_vertices"] = array1d(t.normals.vertices);
                td["normal_deltas"] = vec3s(t.normals.deltas);
                targets.append(td);
              }
              d["targets"] = targets;
              meshes.append(d);
            }
            return meshes;
          },
          "Render meshes (positions, normals, texcoords, triangle indices, world) with sparse position and normal "
          "deltas per expression that moves them")
      .def(
          "pose_vrml",
          [](const FaceRig& r, const py::object& weights) {
            std::vector<float> w = weightsFrom(r, weights);
            return writeVrml(*r.poseScene(w));
          },
          py::arg("weights"), "the posed face as VRML97 text");

  py::class_<PyAnimation, std::shared_ptr<PyAnimation>>(m, "Animation",
                                                          "Expression sets, actions and a script over a rig's expressions.")
      .def_property_readonly("names", [](const PyAnimation& a) { return a.names; })
      .def_property_readonly("actions",
                             [](const PyAnimation& a) {
                               std::vector<std::string> n;
                               for (std::size_t i = 0; i < a.library->size(); ++i) n.push_back((*a.library)[i].name());
                               return n;
                             })
      .def_property_readonly("has_script", [](const PyAnimation& a) { return a.script.has_value(); })
      .def(
          "timeline",
          [](const PyAnimation& a, double fps, std::optional<double> duration, std::optional<std::uint64_t> seed) {
            if (!a.script) raise("the animation has no script");
            if (!(fps > 0)) raise("fps must be > 0");
            double d = duration ? *duration : anim::naturalDuration(*a.script, *a.library);
            return timelineArray(anim::renderTimeline(a.library, *a.script, fps, d, seed));
          },
          py::arg("fps") = 30.0, py::arg("duration") = py::none(), py::arg("seed") = py::none(),
          "The script played on a fresh runtime, sampled at frame i / fps: a (frames, expressions) array");

  m.def("load_animation", &loadAnimationTexts, py::arg("rig"), py::arg("expressions") = py::none(),
        py::arg("actions") = py::none(), py::arg("script") = py::none(),
        "From texts (a str, or a list of str or (name, text) pairs). `rig` is a Rig or a list of expression names.");
  m.def("load_animation_files", &loadAnimationFiles, py::arg("rig"), py::arg("expressions") = std::vector<std::string>{},
        py::arg("actions") = std::vector<std::string>{}, py::arg("script") = "", "From files (paths).");

  struct PyRuntime {
    std::shared_ptr<PyAnimation> animation;
    std::unique_ptr<anim::Runtime> runtime;
  };
  py::class_<PyRuntime>(m, "Runtime", "The director (paper sections 4 and 5): time in, weights out.")
      .def(py::init([](std::shared_ptr<PyAnimation> a, std::optional<std::uint64_t> seed) {
             anim::RuntimeOptions o;
             o.seed = seed;
             return PyRuntime{a, std::make_unique<anim::Runtime>(a->library, o)};
           }),
           py::arg("animation"), py::arg("seed") = py::none())
      .def(
          "load_script",
          [](PyRuntime& r, double offset) {
            if (!r.animation->script) raise("the animation has no script");
            r.runtime->load(*r.animation->script, offset);
          },
          py::arg("offset") = 0.0, "schedules the animation's script (its times offset by `offset` seconds)")
      .def("advance",
           [](PyRuntime& r, double dt) {
             if (!(dt >= 0)) raise("dt must be >= 0");
             r.runtime->advance(dt);
           },
           py::arg("dt"), "moves time forward by dt seconds")
      .def("advance_to",
           [](PyRuntime& r, double t) { r.runtime->advanceTo(t); }, py::arg("t"))
      .def_property_readonly("time", [](const PyRuntime& r) { return r.runtime->time(); })
      .def_property_readonly("weights",
                             [](const PyRuntime& r) {
                               auto w = r.runtime->weights();
                               return array1d(std::vector<float>(w.begin(), w.end()));
                             },
                             "the weights at time (rig order), as of the last advance")
      .def_property_readonly("groups", [](const PyRuntime& r) { return r.runtime->groupNames(); })
      .def(
          "declare_group", [](PyRuntime& r, const std::string& g, double alpha) { return r.runtime->declareGroup(g, alpha); },
          py::arg("group"), py::arg("alpha") = 0.0)
      .def(
          "start",
          [](PyRuntime& r, const std::string& action, const std::string& group, double speed, bool loop) {
            auto a = r.animation->library->find(action);
            if (!a) raise("unknown action '" + action + "'" + r.animation->library->suggest(action));
            auto g = r.runtime->findGroup(group);
            if (!g) raise("unknown group '" + group + "'");
            if (!(speed >= 0)) raise("speed must be >= 0");
            r.runtime->start(*a, *g, {speed, loop});
          },
          py::arg("action"), py::arg("group"), py::arg("speed") = 1.0, py::arg("loop") = false)
      .def(
          "stop",
          [](PyRuntime& r, const std::string& action) {
            auto a = r.animation->library->find(action);
            if (!a) raise("unknown action '" + action + "'");
            r.runtime->stop(*a);
          },
          py::arg("action"))
      .def(
          "set_alpha",
          [](PyRuntime& r, const std::string& group, double alpha, double over) {
            auto g = r.runtime->findGroup(group);
            if (!g) raise("unknown group '" + group + "'");
            if (!(alpha >= 0 && alpha <= 1) || !(over >= 0)) raise("alpha must be in [0, 1] and over >= 0");
            r.runtime->setAlpha(*g, alpha, over);
          },
          py::arg("group"), py::arg("alpha"), py::arg("over") = 0.0);

  m.def(
      "bake_wrl",
      [](const FaceRig& rig, const py::object& weights, double fps, bool loop, bool compact, const std::string& parts,
         bool pace, bool grid) {
        anim::WeightTimeline tl = timelineFrom(rig, weights, fps);
        VrmlBakeOptions o;
        o.grid = grid;
        o.loop = loop;
        o.compact = compact;
        o.pace = pace;
        if (!meshPartsNamed(parts, o.parts)) raise("parts must be 'smaller', 'split', 'shared' or 'whole', not '" + parts + "'");
        DiagnosticSink sink;
        auto scene = bakeToVrml(rig, tl, o, nullptr, sink);
        if (!scene) raise("the bake failed", sink);
        return py::bytes(writeVrml(*scene));
      },
      py::arg("rig"), py::arg("weights"), py::arg("fps") = 30.0, py::arg("loop") = false, py::arg("compact") = false,
      py::arg("parts") = "smaller", py::arg("pace") = true, py::arg("grid") = true,
      "The animation (a (frames, expressions) weight array at fps) baked into VRML97 interpolators: .wrl bytes. "
      "parts: moving meshes split where smaller, wherever possible in parts by keys ('split') or as one still and one moving part ('shared'), or never ('whole'), as iface bake --parts; "
      "pace=False: keyed by the clock, as iface bake --no-pace; grid=False: points as decimals, as iface bake --no-grid");
#ifdef IFACE_HAVE_GLTF
  m.def(
      "bake_glb",
      [](const FaceRig& rig, const py::object& weights, double fps, bool draco, bool meshopt) {
        std::optional<anim::WeightTimeline> tl;
        if (!weights.is_none()) tl = timelineFrom(rig, weights, fps);
        GltfOptions o;
        o.draco = draco;
        o.meshopt = meshopt;
        DiagnosticSink sink;
        std::string out;
        if (!rigToGltf(rig, tl ? &*tl : nullptr, o, out, nullptr, sink)) raise("the glTF export failed", sink);
        return py::bytes(out);
      },
      py::arg("rig"), py::arg("weights") = py::none(), py::arg("fps") = 30.0, py::arg("draco") = false,
      py::arg("meshopt") = false,
      "The face with one morph target per expression, animated by the weights (None: no animation): .glb bytes");
#endif
}
