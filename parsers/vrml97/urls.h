// Url handling for EXTERNPROTO and Inline (clause 4.5): only local files are ever read.
#pragma once

#include <string>

namespace iface {

struct UrlTarget {
  enum class Kind {
    kLocal,       // a local file path (relative urls are resolved against the referencing file)
    kRemote,      // http:, https:, ftp: ... : never fetched
    kBuiltinUrn,  // urn:web3d:vrml97:node:NAME names a built-in node (fragment holds NAME)
    kOther,       // another urn:, data:, javascript: ...
  };
  Kind kind = Kind::kOther;
  std::string path;      // kLocal: the file path
  std::string fragment;  // text after '#' (the PROTO name), or the built-in node name
};

// Classifies a url string. `base_dir` is the directory of the file that holds the url.
UrlTarget classifyUrl(const std::string& url, const std::string& base_dir);

// True when `path` (resolved: "..", symbolic links) lies inside the canonical directory `root`.
bool isInsideRoot(const std::string& path, const std::string& root);

}  // namespace iface
