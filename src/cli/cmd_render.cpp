// iface render (RIG [--weights ... | --set ...] | FILE.wrl) -o OUT.png: a preview picture.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/render_common.h"
#include "iface/render/render.h"
#include "iface/rig/rig.h"

namespace iface::cli {

bool parseImageSize(const std::string& text, int& width, int& height) {
  std::size_t x = text.find_first_of("xX");
  auto w = parseCount(text.substr(0, x));
  auto h = x == std::string::npos ? w : parseCount(text.substr(x + 1));
  if (!w || !h || *w < 1 || *h < 1 || *w > kMaxPictureSide || *h > kMaxPictureSide) return false;
  width = static_cast<int>(*w);
  height = static_cast<int>(*h);
  return true;
}

bool looksLikeRig(const std::string& path) {
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char head[5] = {};
    std::size_t n = std::fread(head, 1, sizeof head, f);
    std::fclose(f);
    if (n == sizeof head) return std::memcmp(head, "IFRIG", 5) == 0;
  }
  return path.size() > 4 && path.compare(path.size() - 4, 4, ".rig") == 0;
}

std::vector<OptionSpec> pictureOptions() {
  return {
      {"--view", "", true, false, "VIEW", "front (default), left, right, top, three-quarter or viewpoint"},
      {"--shading", "", true, false, "MODE", "pixel (default: lit per sample) or vertex (Gouraud)"},
      {"--samples", "", true, false, "N", "supersampling: N x N samples per pixel, 1..8 (default 3)"},
      {"--background", "", true, false, "R,G,B", "background colour, components 0..1 (default: the scene's or grey)"},
      {"--transparent", "", false, false, "", "transparent background (alpha = coverage)"},
      {"--max-expanded", "", true, false, "NODES", "cap on the nodes drawn with every USE expanded (default 1000000)"},
      {"--max-memory", "", true, false, "BYTES", "cap on the expanded meshes in memory (default 2 GiB)"},
  };
}

bool pictureOptionsFrom(const Args& args, RenderOptions& out) {
  if (args.has("--view")) {
    auto v = viewFromName(args.get("--view"));
    if (!v) {
      args.usageError("--view: '" + args.get("--view") +
                      "' is not one of front, left, right, top, three-quarter, viewpoint");
      return false;
    }
    out.view = *v;
  }
  if (args.has("--shading")) {
    std::string s = args.get("--shading");
    if (s == "pixel")
      out.shading = Shading::kPerPixel;
    else if (s == "vertex")
      out.shading = Shading::kGouraud;
    else {
      args.usageError("--shading: '" + s + "' is not pixel or vertex");
      return false;
    }
  }
  if (args.has("--samples")) {
    auto n = parseCount(args.get("--samples"));
    if (!n || *n < 1 || *n > 8) {
      args.usageError("--samples needs a whole number from 1 to 8");
      return false;
    }
    out.supersample = static_cast<int>(*n);
  }
  if (args.has("--background")) {
    std::string s = args.get("--background");
    for (char& c : s)
      if (c == ',') c = ' ';
    std::istringstream in(s);
    std::string tok;
    std::vector<float> c;
    bool ok = true;
    while (in >> tok) {
      auto v = parseNumber(tok);
      if (!v || *v < 0 || *v > 1)
        ok = false;
      else
        c.push_back(static_cast<float>(*v));
    }
    if (!ok || c.size() != 3) {
      args.usageError("--background needs three numbers from 0 to 1, as R,G,B");
      return false;
    }
    out.background = Vec3{c[0], c[1], c[2]};
  }
  out.transparent_background = args.has("--transparent");
  if (args.has("--max-expanded")) {
    auto n = parseCount(args.get("--max-expanded"));
    if (!n || *n < 1) {
      args.usageError("--max-expanded needs a positive number of nodes");
      return false;
    }
    out.max_expanded_nodes = static_cast<std::size_t>(*n);
  }
  if (args.has("--max-memory")) {
    auto n = parseCount(args.get("--max-memory"));
    if (!n || *n < 1) {
      args.usageError("--max-memory needs a positive number of bytes");
      return false;
    }
    out.max_memory_bytes = static_cast<std::size_t>(*n);
  }
  return true;
}

int runRender(int argc, char** argv) {
  std::vector<OptionSpec> opts = {
      {"--output", "-o", true, false, "OUT.png", "the PNG to write (required)"},
      {"--size", "", true, false, "WxH", "picture size in pixels (default 512x512)"},
      {"--weights", "-w", true, false, "\"W1 W2 ...\"", "RIG: weights in the rig's expression order"},
      {"--set", "-s", true, true, "NAME=W", "RIG: one expression's weight (repeat)"},
  };
  for (OptionSpec& o : pictureOptions()) opts.push_back(o);
  for (OptionSpec& o : vrmlInputOptions()) opts.push_back(o);
  opts.push_back(strictOption());
  Args args("render",
            "(RIG [--weights \"w1 w2 ...\" | --set NAME=W ...] | FILE.wrl) -o OUT.png [--size WxH] [--view VIEW]",
            "Draws a preview picture of a VRML97 file, or of a face rig in a pose, with a small\n"
            "software rasterizer: z-buffer, perspective camera, the VRML97 lighting model with a\n"
            "headlight and two fixed key lights (or the scene's DirectionalLights), Material colours,\n"
            "Color nodes, ImageTexture and PixelTexture, back faces culled for solid geometry, and\n"
            "supersampled edges. The input is a rig when it starts with the rig magic bytes \"IFRIG\"\n"
            "(or ends in .rig); a rig is drawn posed (all weights 0 give the canonical face) and\n"
            "framed on its canonical face and the pose together, so small expressions line up with\n"
            "the canonical face and a turned head stays in the picture. The same input and options\n"
            "give the same pixels. Progress is shown on stderr when it is a terminal.\n"
            "Views (fitted to the scene's bounding box): front from +Z looking down -Z (the default\n"
            "Viewpoint's direction), left from -X, right from +X, top from +Y (-Z up), three-quarter\n"
            "the front view turned 35 degrees toward +X and raised 15; viewpoint uses the scene's\n"
            "first Viewpoint as written.\n"
            "VRML input is read leniently (extension nodes and fields skipped with a warning) unless\n"
            "--strict is given.\n"
            "Exit status: 0 when the picture was written, 1 on an input or output error, 2 on a usage\n"
            "error.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().size() != 1) return args.usageError("expected one input (a RIG or a .wrl file)");
  if (!args.has("--output")) return args.usageError("no output: give -o OUT.png");
  RenderOptions ro;
  if (args.has("--size") && !parseImageSize(args.get("--size"), ro.width, ro.height))
    return args.usageError("--size needs WxH with both sides from 1 to " + std::to_string(kMaxPictureSide));
  if (!pictureOptionsFrom(args, ro)) return kExitUsage;

  const std::string& input = args.positionals()[0];
  DiagnosticSink sink;
  std::unique_ptr<FaceRig> rig;
  std::unique_ptr<Scene> owned;
  const Scene* scene = nullptr;
  if (looksLikeRig(input)) {
    rig = FaceRig::load(input, sink);
    printDiagnostics(sink);
    if (!rig) return kExitError;
    std::vector<float> w;
    if (!weightsFromArgs(args, *rig, w)) return kExitUsage;
    owned = rig->poseScene(w);
    scene = owned.get();
    // Frame the canonical face and the pose together: small expressions keep the canonical
    // face's framing, and a turned head stays in the picture.
    if (ro.view != View::kViewpoint) {
      DiagnosticSink quiet;
      Bounds box = sceneBounds(rig->canonicalScene(), quiet);
      Bounds posed = sceneBounds(*scene, quiet);
      if (posed.valid) {
        box.add(posed.lo);
        box.add(posed.hi);
      }
      ro.camera = frameCamera(box, ro.view, static_cast<float>(ro.width) / static_cast<float>(ro.height),
                              ro.field_of_view, ro.frame_margin);
    }
    // Textures of a rig's face resolve next to the rig file.
    std::string dir = std::filesystem::path(input).parent_path().string();
    ro.base_dir = dir.empty() ? "." : dir;
  } else {
    if (args.has("--weights") || args.has("--set"))
      return args.usageError("--weights and --set need a RIG input, not a VRML file");
    ParseOptions po;
    if (!parseOptionsFrom(args, po)) return kExitUsage;
    lenientFrom(args, true, po);
    owned = loadScene(input, po);
    if (!owned) return kExitError;
    ro.resolver = po.resolver;  // textures under the same --root and --max-size as the scene
    scene = owned.get();
  }

  DiagnosticSink rsink;
  Image img;
  {
    Progress progress("render", "drawing", 100);
    ro.progress = [&progress](double f) { progress.step(static_cast<std::size_t>(f * 100 + 0.5), "%"); };
    img = renderScene(*scene, ro, rsink);
  }
  printDiagnostics(rsink);
  // A refused resource (a texture outside --root, a device, over the cap) is an error: no picture.
  if (rsink.hasErrors()) return kExitError;
  if (Result<void> saved = img.savePng(args.get("--output")); !saved) {
    std::fprintf(stderr, "iface render: error: %s\n", saved.error().c_str());
    return kExitError;
  }
  return kExitOk;
}

}  // namespace iface::cli
