// Bake benchmark (issue: glTF export, performance): a 60 s, 30 fps animation of a face baked to
// glTF — time, and file size against a dense-morph export of the same animation (every target
// stored in full, as exporters without sparse accessors write it), both measured in this run.
// The face is Jane (../shared/faces/facegen, with the BLE of samples/facegen/jane-ble.txt) when
// present, else the project's sample head.
//
// usage: bake_bench [--shared DIR] [--runs N]
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "bench_support.h"
#include "exporters/gltf/gltf.h"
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
  std::string rig_path = tmp + "/bake-face.rig", face = "sample head";
  std::string tri = shared + "/faces/facegen/Jane.tri";
  int rc;
  if (fs::exists(tri)) {
    face = "Jane (FaceGen, 5850 vertices)";
    rc = std::system((bin + " import-tri " + tri + " -o " + tmp + "/jane-bake --head-rotations 30 2>/dev/null && " + bin +
                      " extract --dir " + tmp + "/jane-bake --order " + src + "/samples/facegen/jane-ble.txt -o " + rig_path +
                      " 2>/dev/null")
                         .c_str());
  } else {
    rc = std::system((bin + " extract --dir " + std::string(IFACE_BINARY_DIR) + "/samples/head -o " + rig_path + " 2>/dev/null").c_str());
  }
  if (rc != 0) {
    std::fprintf(stderr, "bake_bench: could not make the rig\n");
    return 1;
  }
  DiagnosticSink sink;
  auto rig = FaceRig::load(rig_path, sink);
  anim::AnimationFiles files;
  for (const auto& e : fs::directory_iterator(src + "/samples/anim"))
    if (e.path().extension() == ".act") files.action_files.push_back(e.path().string());
  files.expression_files = {src + "/samples/anim/expressions.set"};
  files.script_file = src + "/samples/anim/demo.script";
  auto animation = anim::loadAnimation(rig->expressionNames(), files, sink);
  if (!rig || !animation) {
    std::fprintf(stderr, "%s", sink.formatAll().c_str());
    return 1;
  }
  anim::WeightTimeline tl;
  double timeline_s = bench::bestOf(runs, [&] { tl = anim::renderTimeline(animation->library, *animation->script, 30, 60); });
  std::string out, dense;
  GltfReport report, dense_report;
  GltfOptions opts, dense_opts;
  dense_opts.dense_targets = true;
  dense_opts.dense_targets_everywhere = true;
  double bake_s = bench::bestOf(runs, [&] {
    DiagnosticSink s;
    report = {};
    rigToGltf(*rig, &tl, opts, out, &report, s);
  });
  double dense_s = bench::bestOf(runs, [&] {
    DiagnosticSink s;
    dense_report = {};
    rigToGltf(*rig, &tl, dense_opts, dense, &dense_report, s);
  });
  std::printf("bake of %s: 60 s at 30 fps = %zu frames, %zu expressions\n", face.c_str(), tl.frames, tl.names.size());
  std::printf("  weight timeline (animator): %.1f ms\n", timeline_s * 1e3);
  std::printf("  bake to glTF: %.1f ms; %zu morph targets (%zu sparse), weights keys %zu -> %zu (tolerance 0.001)\n",
              bake_s * 1e3, report.morph_targets, report.sparse_targets, report.keys_before, report.keys_after);
  std::printf("  file size: %.2f MB sparse vs %.2f MB dense-morph export (ratio %.2f); dense bake %.1f ms\n",
              out.size() / 1e6, dense.size() / 1e6, static_cast<double>(out.size()) / dense.size(), dense_s * 1e3);
  return 0;
}
