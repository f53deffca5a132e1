// libFuzzer target over expression sets (named weight vectors and sums over the BLE, paper 3):
// parse and add to the sample head's table; every added name must give finite weights.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace iface;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  anim::ExpressionTable table(fuzz::sampleBle());
  DiagnosticSink sink;
  anim::loadExpressions(text, "fuzz.set", table, sink);
  for (const std::string& name : table.namedExpressions()) {
    auto w = table.weights(name);
    if (!w) std::abort();  // a listed name must resolve
    for (double x : *w)
      if (!std::isfinite(x)) std::abort();
  }
  return 0;
}
