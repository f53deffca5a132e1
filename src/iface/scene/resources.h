// The files a node's url field names (ImageTexture and MovieTexture 6.22/6.28, AudioClip 6.3),
// read through a Resolver: the first url that can be read is used (clause 4.5.2), relative urls
// resolve against the file the url was written in (4.5.3), and a refusal (outside --root, not a
// regular file, over a size cap) is an error at the url's position that ends the search.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "iface/base/diagnostics.h"
#include "iface/base/resolver.h"
#include "iface/scene/node.h"

namespace iface {

struct UrlFieldRequest {
  ResourceKind kind = ResourceKind::kTexture;
  // The reader's own cap (0: the resolver's alone). Unit: bytes.
  std::size_t max_bytes = 0;
  // The directory for relative urls when the node has no file (a scene built in memory).
  std::string fallback_base_dir;
  // When it returns true for a located resource's key, the caller already holds what it made of
  // those bytes: the url is returned without reading (UrlFetched::bytes empty, cached true).
  std::function<bool(const std::string& key)> have;
  // Called on the bytes read; returning false (after the caller reported why) tries the next url.
  std::function<bool(const ResourceRef& ref, const std::string& bytes)> accept;
};

struct UrlFetched {
  std::string url;  // as written
  ResourceRef ref;
  std::string bytes;
  bool cached = false;
};

// The resource of `node`'s "url" field. nullopt when none could be read; then either an error was
// reported (a refusal) or `*why` says what was tried (for the caller's warning).
std::optional<UrlFetched> fetchUrlField(const Node& node, const UrlFieldRequest& request, Resolver& resolver,
                                        DiagnosticSink& sink, std::string* why = nullptr);

// The file to read for an AudioClip (clause 6.3) or a MovieTexture used as a sound source: its
// bytes and resolved name. For every reader of sound (lip sync, `check --resources`). Missing
// files are a warning; refusals an error; both at the url field.
std::optional<UrlFetched> fetchAudioClip(const Node& audio_clip, Resolver& resolver, DiagnosticSink& sink);

}  // namespace iface
