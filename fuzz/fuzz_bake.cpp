// libFuzzer target over the bakes of a rig file (docs/vrml-bake.md, docs/gltf.md): when the bytes
// load as a rig, a short timeline that moves every expression (weights above 1 and below 0
// included, paper 3) is baked into the plain VRML97 form (moving meshes split where smaller,
// everywhere the split by keys allows, and in the shared form), the compact form and, with glTF
// support, a .glb; each result is
// written out. A rig from an untrusted source must give a file or a diagnostic, never a crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "exporters/vrml/bake.h"
#include "exporters/vrml/writer.h"
#include "fuzz/rig_input.h"
#include "iface/rig/rig.h"
#if IFACE_HAVE_GLTF
#include "exporters/gltf/gltf.h"
#endif

namespace {

// Rigs with more points than this are only loaded (fuzz_rig reads them): baking one poses every
// frame, and the fuzzer should spend its time on many small inputs. Unit: points.
constexpr std::size_t kMaxPoints = 20000;

void bakeRig(std::string_view bytes) {
  using namespace iface;
  DiagnosticSink sink;
  auto rig = FaceRig::fromBytes(bytes, "fuzz.rig", sink);
  if (!rig) return;
  std::size_t points = 0;
  for (const RigMesh& m : rig->meshes()) points += m.points.size();
  if (points > kMaxPoints) return;
  // Five frames at 10 fps; expression e at frame f has weight pattern[(f + e) % 5].
  constexpr float kPattern[5] = {0.0f, 1.0f, -0.6f, 0.4f, 2.0f};
  anim::WeightTimeline tl;
  tl.names = rig->expressionNames();
  tl.fps = 10;
  tl.frames = 5;
  for (std::size_t f = 0; f < tl.frames; ++f)
    for (std::size_t e = 0; e < tl.names.size(); ++e) tl.weights.push_back(kPattern[(f + e) % 5]);
  WriteOptions wo;
  wo.pack_numbers = true;
  for (int form = 0; form < 4; ++form) {
    VrmlBakeOptions o;
    o.loop = form == 1;
    o.compact = form == 2;
    if (form == 1) o.parts = VrmlBakeOptions::MeshParts::kSplit;
    if (form == 3) o.parts = VrmlBakeOptions::MeshParts::kShared;
    DiagnosticSink bs;
    VrmlBakeReport report;
    auto scene = bakeToVrml(*rig, tl, o, &report, bs);
    if (scene) (void)writeVrml(*scene, wo);
    else if (!bs.hasErrors()) std::abort();  // a failed bake says why
  }
#if IFACE_HAVE_GLTF
  GltfOptions go;
  std::string glb;
  DiagnosticSink gs;
  if (!rigToGltf(*rig, &tl, go, glb, nullptr, gs) && !gs.hasErrors()) std::abort();
#endif
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  iface::fuzz::eachRigInput(data, size, bakeRig);
  return 0;
}
