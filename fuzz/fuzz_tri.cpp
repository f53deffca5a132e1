// libFuzzer target over the FaceGen TRI reader (docs/facegen-tri.md): whatever the bytes, no
// crash and no allocation beyond what the bytes can hold; what loads must be consistent.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "parsers/tri/tri.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace iface;
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  DiagnosticSink sink;
  auto head = parseTri(bytes, "fuzz.tri", sink);
  if (!head) return 0;
  const auto n = static_cast<std::int64_t>(head->vertices.size());
  for (const auto& t : head->triangles)
    for (std::int32_t v : t)
      if (v < 0 || v >= n) std::abort();  // the reader promises indices in range
  for (const auto& m : head->morphs)
    if (m.indices.size() != m.positions.size()) std::abort();
  return 0;
}
