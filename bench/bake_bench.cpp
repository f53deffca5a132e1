// Bake benchmark (issue: glTF export, performance): a 60 s, 30 fps animation of a face baked to
// glTF — time, and file size against a dense-morph export of the same animation (every target
// stored in full, as exporters without sparse accessors write it), both measured in this run.
// The faces: the project's sample head (the demo) and Jane (../shared/faces/facegen, with the BLE of
// samples/facegen/jane-ble.txt) when present; each plain and with --meshopt, as ratios to the
// dense-morph export of the same animation; and the VRML97 bakes of the same animation (plain,
// all split, compact) against the same export.
//
// usage: bake_bench [--shared DIR] [--runs N]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "bench_support.h"
#include "exporters/gltf/gltf.h"
#include "exporters/vrml/bake.h"
#include "exporters/vrml/writer.h"
#include "iface/base/file_io.h"
#include "iface/anim/timeline.h"
#include "parsers/anim/load.h"

namespace {
using namespace iface;
namespace fs = std::filesystem;
}  // namespace

int main(int argc, char** argv) {
  std::string shared = std::string(IFACE_SOURCE_DIR) + "/../shared";
  int runs = 5;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--shared" && i + 1 < argc) shared = argv[++i];
    else if (a == "--runs" && i + 1 < argc) runs = std::atoi(argv[++i]);
    else if (a == "--help" || a == "-h") {
      std::printf("usage: bake_bench [--shared DIR] [--runs N]\n");
      return 0;
    }
  }
  std::string bin = std::string(IFACE_BINARY_DIR) + "/bin/iface";
  std::string tmp = std::string(IFACE_BINARY_DIR) + "/bench-tmp";
  std::string src = IFACE_SOURCE_DIR;
  fs::create_directories(tmp);
  // The faces: the sample head always, Jane when ../shared has her.
  struct Face {
    std::string name, rig;
  };
  std::vector<Face> faces;
  if (std::system((bin + " extract --dir " + std::string(IFACE_BINARY_DIR) + "/samples/head -o " + tmp +
                   "/bake-head.rig 2>/dev/null").c_str()) == 0)
    faces.push_back({"sample head (demo)", tmp + "/bake-head.rig"});
  std::string tri = shared + "/faces/facegen/Jane.tri";
  if (fs::exists(tri) &&
      std::system((bin + " import-tri " + tri + " -o " + tmp + "/jane-bake --head-rotations 30 2>/dev/null && " + bin +
                   " extract --dir " + tmp + "/jane-bake --order " + src + "/samples/facegen/jane-ble.txt -o " + tmp +
                   "/bake-jane.rig 2>/dev/null")
                      .c_str()) == 0)
    faces.push_back({"Jane (FaceGen, 5850 vertices)", tmp + "/bake-jane.rig"});
  if (faces.empty()) {
    std::fprintf(stderr, "bake_bench: could not make a rig\n");
    return 1;
  }
  for (const Face& face : faces) {
    DiagnosticSink sink;
    auto rig = FaceRig::load(face.rig, sink);
    if (!rig) {
      std::fprintf(stderr, "%s", sink.formatAll().c_str());
      return 1;
    }
    anim::AnimationFiles files;
    for (const auto& e : fs::directory_iterator(src + "/samples/anim"))
      if (e.path().extension() == ".act") files.action_files.push_back(e.path().string());
    files.expression_files = {src + "/samples/anim/expressions.set"};
    files.script_file = src + "/samples/anim/demo.script";
    auto animation = anim::loadAnimation(rig->expressionNames(), files, sink);
    if (!animation) {
      std::fprintf(stderr, "%s", sink.formatAll().c_str());
      return 1;
    }
    anim::WeightTimeline tl;
    double timeline_s = bench::bestOf(runs, [&] { tl = anim::renderTimeline(animation->library, *animation->script, 30, 60); });
    // The baseline: every expression a dense target of every moving mesh (what exporters without
    // sparse accessors or per-mesh targets write), the same animation.
    GltfOptions dense_opts;
    dense_opts.dense_targets = true;
    dense_opts.dense_targets_everywhere = true;
    std::string dense;
    double dense_s = bench::bestOf(runs, [&] {
      DiagnosticSink s;
      rigToGltf(*rig, &tl, dense_opts, dense, nullptr, s);
    });
    std::printf("bake of %s: 60 s at 30 fps = %zu frames, %zu expressions; weight timeline %.1f ms\n", face.name.c_str(),
                tl.frames, tl.names.size(), timeline_s * 1e3);
    std::printf("  dense-morph export (baseline): %.3f MB, %.1f ms\n", dense.size() / 1e6, dense_s * 1e3);
    std::string plain_out, meshopt_out;
    for (bool meshopt : {false, true}) {
      GltfOptions opts;
      opts.meshopt = meshopt;
      GltfReport report;
      std::string out;
      double bake_s = bench::bestOf(runs, [&] {
        DiagnosticSink s;
        report = {};
        rigToGltf(*rig, &tl, opts, out, &report, s);
      });
      std::printf("  %-9s %.3f MB = %.3f x the dense-morph export; %zu morph targets (%zu sparse), weights keys %zu -> %zu; "
                  "%.1f ms (%.2f x)\n",
                  meshopt ? "--meshopt" : "plain", out.size() / 1e6, static_cast<double>(out.size()) / dense.size(),
                  report.morph_targets, report.sparse_targets, report.keys_before, report.keys_after, bake_s * 1e3,
                  bake_s / dense_s);
      (meshopt ? meshopt_out : plain_out) = out;
    }
    // The VRML97 bakes of the same timeline (docs/vrml-bake.md): the plain form with moving meshes
    // split where smaller and on their paces (the default), keyed by the clock, split everywhere
    // the split allows, its gzip, and the compact form, as ratios to the same dense-morph export.
    {
      WriteOptions wo;
      wo.pack_numbers = true;
      struct Form {
        const char* name;
        VrmlBakeOptions::MeshParts parts;
        bool compact;
        bool pace;
      };
      for (const Form& form : {Form{".wrl plain", VrmlBakeOptions::MeshParts::kSmaller, false, true},
                               Form{".wrl --no-pace", VrmlBakeOptions::MeshParts::kSmaller, false, false},
                               Form{".wrl --parts split", VrmlBakeOptions::MeshParts::kSplit, false, true},
                               Form{".wrl --compact", VrmlBakeOptions::MeshParts::kSmaller, true, true}}) {
        VrmlBakeOptions vo;
        vo.loop = true;
        vo.parts = form.parts;
        vo.compact = form.compact;
        vo.pace = form.pace;
        std::string text;
        VrmlBakeReport report;
        double vrml_s = bench::bestOf(std::min(runs, 3), [&] {
          DiagnosticSink s;
          report = {};
          auto scene = bakeToVrml(*rig, tl, vo, &report, s);
          text = scene ? writeVrml(*scene, wo) : std::string();
        });
        std::printf("  %-18s %.3f MB = %.3f x the dense-morph export (.gz %.3f MB); %zu interpolators, %zu keys; %.1f ms\n",
                    form.name, text.size() / 1e6, static_cast<double>(text.size()) / dense.size(),
                    form.compact ? 0.0 : gzipCompress(text).size() / 1e6, report.interpolators, report.keys, vrml_s * 1e3);
      }
    }
    // The size reference: gltfpack -cc (meshoptimizer's own packer, its default 14-bit positions
    // and 8-bit normals) on the plain file of the same animation.
    const std::string plain_path = tmp + "/bake-plain.glb", packed_path = tmp + "/bake-gltfpack.glb";
    {
      std::FILE* f = std::fopen(plain_path.c_str(), "wb");
      if (f) {
        std::fwrite(plain_out.data(), 1, plain_out.size(), f);
        std::fclose(f);
      }
    }
    if (std::system(("gltfpack -cc -i " + plain_path + " -o " + packed_path + " >/dev/null 2>&1").c_str()) == 0) {
      double packed = static_cast<double>(fs::file_size(packed_path));
      std::printf("  gltfpack -cc of the plain file: %.3f MB; --meshopt is %.3f x that (target <= 1.2)\n", packed / 1e6,
                  static_cast<double>(meshopt_out.size()) / packed);
    } else {
      std::printf("  gltfpack could not pack the plain file (not installed, or it refuses the file): no reference\n");
    }
    // This bake as a whole process (reading the rig and the scripts, writing the file), CPU time.
    double plain_cpu = 0;
    {
      std::string cmd = "/usr/bin/time -f '%U %S' -o " + tmp + "/bake-iface.time " + bin + " bake " + face.rig;
      for (const std::string& a : files.action_files) cmd += " --actions " + a;
      for (const std::string& x : files.expression_files) cmd += " --expressions " + x;
      cmd += " --script " + files.script_file + " --duration 60 -q -o " + tmp + "/bake-iface.glb >/dev/null 2>&1";
      double best = 1e300;
      for (int r = 0; r < runs; ++r)
        if (std::system(cmd.c_str()) == 0)
          if (std::FILE* f = std::fopen((tmp + "/bake-iface.time").c_str(), "r")) {
            double u = 0, sy = 0;
            if (std::fscanf(f, "%lf %lf", &u, &sy) == 2) best = std::min(best, u + sy);
            std::fclose(f);
          }
      plain_cpu = best < 1e300 ? std::max(best, 0.01) : 0;  // `time` counts in 10 ms steps
      std::printf("  iface bake, whole process: %.2f s CPU (best of %d)\n", plain_cpu, runs);
    }
    // The peer: Blender 3.4 importing the plain file and exporting it again (dense shape keys), its
    // whole process's CPU time against this bake's (in process, best of the runs above).
    if (std::system("command -v blender >/dev/null 2>&1") == 0) {
      const std::string blended = tmp + "/bake-blender.glb", times = tmp + "/bake-blender.time";
      const std::string cmd = "/usr/bin/time -f '%U %S' -o " + times + " blender -b -noaudio -P " + src +
                              "/bench/blender_gltf_roundtrip.py -- " + plain_path + " " + blended + " >/dev/null 2>&1";
      if (std::system(cmd.c_str()) == 0 && fs::exists(blended)) {
        double u = 0, sy = 0;
        if (std::FILE* f = std::fopen(times.c_str(), "r")) {
          if (std::fscanf(f, "%lf %lf", &u, &sy) != 2) u = sy = 0;
          std::fclose(f);
        }
        double bsize = static_cast<double>(fs::file_size(blended));
        std::printf("  Blender 3.4 (glTF import + export of the plain file): %.3f MB, %.2f s CPU; plain is %.3f x its "
                    "size (target <= 0.5), --meshopt %.3f x; the bake is %.0f x faster in CPU (target >= 100)\n",
                    bsize / 1e6, u + sy, static_cast<double>(plain_out.size()) / bsize,
                    static_cast<double>(meshopt_out.size()) / bsize, (u + sy) / plain_cpu);
      } else {
        std::printf("  Blender could not read and write the plain file: no reference\n");
      }
    } else {
      std::printf("  blender is not installed (apt-get install blender python3-numpy): the Blender comparison is skipped\n");
    }
  }
  return 0;
}
