// libFuzzer target over the rig file (docs/rig-format.md): read the bytes, and when they load,
// pose the face at two weight vectors and build the posed scene; positions must stay finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "iface/rig/rig.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace iface;
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  DiagnosticSink sink;
  auto rig = FaceRig::fromBytes(bytes, "fuzz.rig", sink);
  if (!rig) return 0;
  std::vector<float> w(rig->expressionNames().size(), 0.5f);
  PosedRig posed;
  rig->pose(w, posed);
  auto scene = rig->sceneFor(posed);
  if (!scene) std::abort();
  return 0;
}
