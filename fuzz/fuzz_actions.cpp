// libFuzzer target over the action language (paper 4.1): parse and compile against the sample
// head's expressions, then sample every compiled action's curves, which must stay finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "fuzz/fuzz_common.h"
#include "iface/anim/runtime.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace iface;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  auto lib = std::make_shared<anim::ActionLibrary>(fuzz::sampleExpressions());
  DiagnosticSink sink;
  if (!anim::loadActions(text, "fuzz.act", fuzz::sampleExpressions(), *lib, sink)) return 0;
  // Play each action briefly: weights must be finite numbers whatever the curves say.
  anim::Runtime rt(lib);
  std::uint32_t g = rt.declareGroup("fuzz", 1.0);
  for (std::uint32_t a = 0; a < lib->size() && a < 8; ++a) rt.start(a, g);
  for (int i = 1; i <= 20; ++i) {
    rt.advanceTo(i * 0.25);
    for (float w : rt.weights())
      if (!std::isfinite(w)) std::abort();
  }
  return 0;
}
