// The rig-file targets' input (fuzz_rig, fuzz_bake): the bytes as they are, and, when they end in
// a CRC section (the tag "CRC ", the rest of its 12-byte header and 4 bytes, docs/rig-format.md),
// again with that CRC made right: nearly every mutant would stop at the integrity check otherwise,
// and the sections behind it would be searched only through the seeds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include <zlib.h>

namespace iface::fuzz {

template <class F>
void eachRigInput(const std::uint8_t* data, std::size_t size, F&& read) {
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  read(bytes);
  constexpr std::size_t kCrcSection = 20;  // Unit: bytes (tag, flags, size, the CRC itself)
  constexpr std::size_t kHeader = 16;      // Unit: bytes (the file's magic, version and count)
  if (size >= kHeader + kCrcSection && bytes.compare(size - kCrcSection, 4, "CRC ") == 0) {
    std::string fixed(bytes);
    const auto crc = static_cast<std::uint32_t>(
        crc32(0L, reinterpret_cast<const Bytef*>(fixed.data()), static_cast<uInt>(size - kCrcSection)));
    std::memcpy(fixed.data() + size - 4, &crc, 4);
    read(std::string_view(fixed));
  }
}

}  // namespace iface::fuzz
