// libFuzzer target over scene scripts (paper 4.2-4.3, 5): parse and compile against the sample
// actions (includes come from an in-memory reader that knows one file), load into a runtime and
// play a few frames; weights must stay finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fuzz/fuzz_common.h"
#include "iface/anim/runtime.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace iface;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  std::string self(text);
  // "include x" of any name gives the input itself: include cycles and fan-out are reachable.
  anim::IncludeReader reader = [&](const std::string& path, const std::string&) {
    return Result<anim::IncludedFile>(anim::IncludedFile{path, self});
  };
  DiagnosticSink sink;
  auto script = anim::loadScript(text, "fuzz.script", *fuzz::sampleLibrary(), sink, reader);
  if (!script) return 0;
  anim::Runtime rt(fuzz::sampleLibrary());
  rt.load(*script);
  for (int i = 1; i <= 40; ++i) {
    rt.advanceTo(i * 0.5);
    for (float w : rt.weights())
      if (!std::isfinite(w)) std::abort();
  }
  return 0;
}
