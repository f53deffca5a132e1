// libFuzzer target over live commands (paper 5: commands on a pipe, one per line): every line of
// the input is a command to a runtime playing the sample actions, with frames in between.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "fuzz/fuzz_common.h"
#include "parsers/anim/live.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace iface;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  anim::Runtime rt(fuzz::sampleLibrary());
  anim::LiveInput input(rt, "<fuzz>", [](const std::string&, const std::string&) {
    return Result<anim::IncludedFile>::failure("no files in the fuzzer");
  });
  double t = 0;
  std::size_t lines = 0;
  while (!text.empty() && lines < 200) {
    std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    DiagnosticSink sink;
    input.line(line, sink);
    t += 0.1;
    rt.advanceTo(t);
    for (float w : rt.weights())
      if (!std::isfinite(w)) std::abort();
    ++lines;
  }
  return 0;
}
