// File input/output at the edge of the program: whole-file reads, gzip detection, atomic-ish writes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "iface/base/result.h"

namespace iface {

// Cap on the size of a file read, and on the size a gzip stream may inflate to. A .wrl.gz can
// expand by a factor of 1000, so the cap is what keeps hostile input from exhausting memory.
// Unit: bytes (1 GiB).
inline constexpr std::size_t kDefaultMaxInputBytes = std::size_t{1} << 30;

// True when the bytes start with the gzip magic number (RFC 1952: 0x1f 0x8b).
bool isGzip(std::string_view bytes);

// Inflates a gzip stream (also concatenated members). Fails with a message when the data is corrupt
// or would exceed max_bytes; the message names the limit as `limit` (the caller's cap).
Result<std::string> gunzip(std::string_view compressed, std::size_t max_bytes = kDefaultMaxInputBytes,
                           std::string_view limit = "the input size cap");

// Compresses with gzip (used by tests and by `fmt -o X.wrl.gz`).
std::string gzipCompress(std::string_view data);

// Reads a whole file. Fails when it cannot be opened or is larger than max_bytes.
Result<std::string> readFile(const std::string& path, std::size_t max_bytes = kDefaultMaxInputBytes);

// Reads a file and inflates it when it is gzip-compressed (by content, whatever its name).
Result<std::string> readMaybeGzipFile(const std::string& path,
                                      std::size_t max_bytes = kDefaultMaxInputBytes);

// Writes a whole file (through a temporary name, renamed into place). A failure's message names
// the path and why.
Result<void> writeFile(const std::string& path, std::string_view data);
// The same for a file given in pieces, written one after the other.
Result<void> writeFile(const std::string& path, const std::vector<std::string_view>& pieces);

// The name every temporary file writeFile makes for `path` starts with (in path's directory):
// ".NAME.tmp-". A process killed between mkstemp and rename leaves one behind; whoever reruns the
// write (a resumed batch) removes those that start with this.
std::string writeFileTemporaryPrefix(const std::string& path);

// Records the open file `fd` as an input of this process, so that writeFile refuses to replace it
// (readFile does it for the files it reads; the resource resolver for the files urls name).
void noteInputFile(int fd);

}  // namespace iface
