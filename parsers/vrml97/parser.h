// VRML97 reader (ISO/IEC 14772-1:1997, clause 5 and Annex A): bytes in, a Scene out, diagnostics
// into a sink. It always returns a scene (possibly partial); the sink says whether it is valid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "iface/base/diagnostics.h"
#include "iface/base/file_io.h"
#include "iface/base/resolver.h"
#include "iface/scene/node.h"

namespace iface {

struct ParseOptions {
  // Where the files that urls name come from (Inline, EXTERNPROTO). The parser reads nothing
  // itself: without a resolver no url is followed (EXTERNPROTO instances are checked against
  // their declared interface only). Confinement (--root), size caps and "never the network" are
  // the resolver's (iface/base/resolver.h); a refusal is an error at the url's position.
  std::shared_ptr<Resolver> resolver;
  // Load the files that Inline nodes name (each becomes one of Scene::externals), detecting
  // cycles. Off by default: an Inline is kept as a node with its url.
  bool load_inlines = false;
  // Read the files that EXTERNPROTO url lists name, and check the declared interface against the
  // PROTO found there.
  bool resolve_externprotos = true;
  // Cap on the text handed to parseVrml, and on each file the resolver reads for this parse
  // (the smaller of this and the resolver's own cap applies). Unit: bytes.
  std::size_t max_input_bytes = kDefaultMaxInputBytes;
  // Cap on how deeply nodes may nest inside nodes (each level is parser stack). Unit: levels.
  std::uint32_t max_nesting_depth = 512;
  // Cap on how many files deep EXTERNPROTO and Inline references may go. Unit: files.
  std::uint32_t max_file_depth = 16;
  // Cap on the number of nodes one parse may create, so that tiny hostile input ("G{}" repeated)
  // cannot exhaust memory; a node costs about 200 bytes. Unit: nodes.
  std::size_t max_nodes = 5'000'000;
  // Keep comments (attached to the next node, field, PROTO or ROUTE) for the writer.
  bool keep_comments = true;
  // Lenient reading, for the verbs that convert or render legacy content: what another browser's
  // extensions add is skipped with a warning instead of failing the file. A node of unknown type
  // is skipped with its body (reading resumes after its matching '}'), an unknown field with its
  // value, a value of the wrong type with its field, a node in a field that does not accept its
  // class is left out, and a ROUTE that names anything skipped is dropped. Each skip is a warning
  // at its position (naming the extension set when known) and an entry of Scene::dropped.
  // Everything else is read as in the strict mode.
  bool lenient = false;
  // Read "#VRML V1.0 ascii" files (parsers/vrml1) into the same scene model, for the verbs that
  // convert, render or upgrade them; off, such a file is an error at 1:1 (as for `check`).
  bool read_vrml1 = false;
};

// Parses VRML97 text. `file_name` is used in diagnostics and to resolve relative urls.
// The text may start with a UTF-8 byte-order mark; gzip data must be inflated by the caller
// (parseVrmlFile does it).
std::unique_ptr<Scene> parseVrml(std::string_view text, const std::string& file_name,
                                 const ParseOptions& options, DiagnosticSink& sink);

// Reads a file (gzip-compressed or not, detected by content) through options.resolver, or through
// a FileResolver with no root when it is null, and parses it; the urls inside are followed
// through the same resolver. The path is the user's (the root does not confine it; urls inside
// it are confined). A file that cannot be read is an error without a line.
std::unique_ptr<Scene> parseVrmlFile(const std::string& path, const ParseOptions& options,
                                     DiagnosticSink& sink);

}  // namespace iface
