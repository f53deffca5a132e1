// libFuzzer target over the rig file (docs/rig-format.md): read the bytes, and when they load,
// pose the face, build the posed scene and blend the stored morph targets (MORF).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz/rig_input.h"
#include "iface/rig/morph.h"
#include "iface/rig/rig.h"

namespace {
void readRig(std::string_view bytes);
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  iface::fuzz::eachRigInput(data, size, readRig);
  return 0;
}

namespace {

void readRig(std::string_view bytes) {
  using namespace iface;
  DiagnosticSink sink;
  auto rig = FaceRig::fromBytes(bytes, "fuzz.rig", sink);
  if (!rig) return;
  std::vector<float> w(rig->expressionNames().size(), 0.5f);
  PosedRig posed;
  rig->pose(w, posed);
  auto scene = rig->sceneFor(posed);
  if (!scene) std::abort();
  if (const MorphTargets* t = rig->morphTargets()) {
    std::vector<Vec3> positions, normals, colors;
    for (const MorphMesh& m : t->meshes) {
      blendMorphMesh(m, w, positions, normals);
      blendMorphColors(m, w, colors);
      for (std::uint32_t i : m.indices)
        if (i >= positions.size()) std::abort();  // the reader checks every triangle corner
    }
  }
}

}  // namespace
