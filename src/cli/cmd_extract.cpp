// iface extract: a face rig from a canonical face and expression faces (paper section 3).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli/commands.h"
#include "cli/common.h"
#include "iface/rig/rig.h"

namespace iface::cli {

namespace fs = std::filesystem;

int runExtract(int argc, char** argv) {
  std::vector<OptionSpec> opts = vrmlInputOptions();
  opts.push_back(strictOption());
  opts.push_back({"--expr", "-e", true, true, "NAME=FILE", "an expression face (NAME defaults to the file's name); repeat, "
                                                          "in BLE order"});
  opts.push_back({"--dir", "", true, false, "DIR", "take DIR/canonical.wrl and every other .wrl in DIR (in the order of "
                                                   "DIR/order.txt when present, else by name)"});
  opts.push_back({"--order", "", true, false, "FILE", "with --dir: the expressions to take, one per line, 'NAME' (the file "
                                                      "NAME.wrl) or 'NAME = FILE' (relative to DIR), in BLE order"});
  opts.push_back({"--output", "-o", true, false, "RIG", "the rig file to write"});
  opts.push_back({"--tolerance", "", true, false, "T", "a vertex moved when it moved more than T times its mesh's "
                                                       "bounding-box diagonal (default 1e-6)"});
  Args args("extract", "CANONICAL.wrl (--expr NAME=FILE)... | --dir DIR  -o RIG",
            "Builds a face rig: for every expression face (the canonical scene with edited geometry or\n"
            "transforms), the indices and offsets of the vertices that moved, the rigid change of every\n"
            "Transform that moved (translation offset, rotation change about its center, scale ratio),\n"
            "and any other numeric field that changed. Meshes and transforms are matched by DEF name, or\n"
            "by their path in the scene where DEF names are missing. The listed order is the order of\n"
            "the Basic Library of Expressions in the rig. See docs/rig.md.\n"
            "The faces are read leniently (extension nodes and fields skipped with a warning) unless\n"
            "--strict is given.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (!args.has("--output")) return args.usageError("-o RIG is required");
  ParseOptions po;
  if (!parseOptionsFrom(args, po)) return kExitUsage;
  lenientFrom(args, true, po);
  ExtractOptions eo;
  if (args.has("--tolerance")) {
    auto t = parseNumber(args.get("--tolerance"));
    if (!t || *t < 0) return args.usageError("--tolerance needs a number >= 0");
    eo.tolerance = *t;
  }
  std::string canonical;
  std::vector<std::pair<std::string, std::string>> exprs;  // name, file
  auto stem = [](const std::string& f) { return fs::path(f).stem().string(); };
  if (args.has("--dir")) {
    if (!args.positionals().empty() || args.has("--expr")) return args.usageError("--dir takes the place of CANONICAL and --expr");
    fs::path dir = args.get("--dir");
    canonical = (dir / "canonical.wrl").string();
    std::error_code ec;
    if (!fs::exists(canonical, ec)) {
      std::fprintf(stderr, "iface extract: error: %s not found\n", canonical.c_str());
      return kExitError;
    }
    fs::path order_path = args.has("--order") ? fs::path(args.get("--order")) : dir / "order.txt";
    std::ifstream order(order_path);
    if (args.has("--order") && !order) {
      std::fprintf(stderr, "iface extract: error: cannot read %s\n", order_path.string().c_str());
      return kExitError;
    }
    std::string line;
    if (order) {
      auto trim = [](std::string s) {
        while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.pop_back();
        std::size_t b = s.find_first_not_of(" \t");
        return b == std::string::npos ? std::string() : s.substr(b);
      };
      while (std::getline(order, line)) {
        line = trim(line);
        if (line.empty() || line[0] == '#') continue;
        std::size_t eq = line.find('=');
        if (eq == std::string::npos) exprs.emplace_back(line, (dir / (line + ".wrl")).string());
        else exprs.emplace_back(trim(line.substr(0, eq)), (dir / trim(line.substr(eq + 1))).string());
      }
    } else {
      std::vector<std::string> files;
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        std::string name = e.path().filename().string();
        if (e.path().extension() == ".wrl" && name != "canonical.wrl") files.push_back(e.path().string());
      }
      std::sort(files.begin(), files.end());
      for (const std::string& f : files) exprs.emplace_back(stem(f), f);
    }
  } else {
    if (args.positionals().size() != 1) return args.usageError("expected one CANONICAL.wrl (or --dir DIR)");
    canonical = args.positionals()[0];
    for (const std::string& e : args.all("--expr")) {
      std::size_t eq = e.find('=');
      if (eq == std::string::npos) exprs.emplace_back(stem(e), e);
      else exprs.emplace_back(e.substr(0, eq), e.substr(eq + 1));
    }
  }
  if (exprs.empty()) return args.usageError("no expression faces given");
  auto canon = loadScene(canonical, po);
  if (!canon) return kExitError;
  std::vector<std::unique_ptr<Scene>> scenes;
  std::vector<std::string> names;
  std::vector<const Scene*> ptrs;
  bool failed = false;
  {
    Progress progress("extract", "reading", exprs.size());
    for (std::size_t i = 0; i < exprs.size(); ++i) {
      progress.step(i + 1, exprs[i].first);
      auto s = loadScene(exprs[i].second, po);
      if (!s) {
        failed = true;
        continue;
      }
      names.push_back(exprs[i].first);
      ptrs.push_back(s.get());
      scenes.push_back(std::move(s));
    }
  }
  if (failed) return kExitError;
  DiagnosticSink sink;
  auto rig = FaceRig::extract(*canon, names, ptrs, eo, sink);
  printDiagnostics(sink);
  if (!rig) return kExitError;
  if (Result<void> saved = rig->save(args.get("--output")); !saved) {
    std::fprintf(stderr, "iface extract: error: %s\n", saved.error().c_str());
    return kExitError;
  }
  std::size_t moved = 0, rigid = 0;
  for (const Expression& e : rig->expressions()) {
    for (const MeshDelta& m : e.meshes) moved += m.indices.size();
    rigid += e.rigid.size();
  }
  std::fprintf(stderr, "iface extract: %zu expressions, %zu meshes, %zu moved vertices in all, %zu rigid changes -> %s\n",
               rig->expressions().size(), rig->meshes().size(), moved, rigid, args.get("--output").c_str());
  return kExitOk;
}

}  // namespace iface::cli
