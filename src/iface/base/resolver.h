// The resource resolver: the one way bytes from outside enter the program. Scene files, Inline
// and EXTERNPROTO files (VRML97 clauses 4.9, 6.25), texture images (6.22), sounds (6.3), and the
// animation language's includes are all asked for by url through a Resolver, which applies the
// policy once: confinement to a root directory (--root), size caps before and after gzip
// inflation, regular files only (a FIFO or a device would block or never end), and never the
// network. Readers report its failures at the url's position; they never open files themselves.
//
// FileResolver reads the file system; MemoryResolver serves a map of names to bytes, for tests,
// the fuzzer and embedders that hold their files in memory.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "iface/base/file_io.h"
#include "iface/base/result.h"

namespace iface {

// What a resource is wanted for: named in messages; decides nothing else.
enum class ResourceKind { kScene, kInline, kExternProto, kTexture, kAudio, kAnimation, kInclude };
std::string_view resourceKindName(ResourceKind kind);

// A url taken apart by its syntax alone (clause 4.5, RFC 3986), touching nothing.
struct ParsedUrl {
  enum class Kind {
    kPath,    // a local path: plain ("a/b.wrl", "/abs.wrl") or file: ("file:///abs.wrl")
    kRemote,  // http:, https:, ftp: : never fetched
    kUrn,     // urn:... (urn:web3d:vrml97:node:NAME names a built-in node)
    kOther,   // data:, javascript:, vrmlscript:, file://host/..., an empty url ...
  };
  Kind kind = Kind::kOther;
  std::string scheme;    // lower case; "" for a plain path
  std::string path;      // kPath: the percent-decoded path, without the fragment
  std::string fragment;  // the text after '#' (an EXTERNPROTO's PROTO name)
  std::string text;      // the url as written, surrounding blanks removed
};
ParsedUrl parseUrl(std::string_view url);

struct ResourceRequest {
  // A url as written in the referencing file; or, when named_by_user, a plain path.
  std::string url;
  // The directory relative urls are resolved against: the referencing file's (clause 4.5.3).
  // Empty: the current directory.
  std::string base_dir;
  ResourceKind kind = ResourceKind::kScene;
  // A path the user named (a command-line argument), not a url inside a file: the root does not
  // confine it, and a pipe or a terminal may be read (still within the size cap).
  bool named_by_user = false;
  // Inflate gzip data (detected by content, RFC 1952); the cap applies to the inflated size too.
  bool inflate_gzip = false;
  // This reader's own cap, applied with the resolver's (the smaller wins); 0: the resolver's
  // alone. Unit: bytes.
  std::size_t max_bytes = 0;
};

// A resource found but not read yet (so that a reader can skip one it already holds).
struct ResourceRef {
  std::string url;       // as requested
  std::string name;      // the resolved name: for diagnostics, and the base of the urls inside it
  std::string key;       // its identity (a canonical path): one file under two names has one key
  std::string fragment;  // the url's fragment
  ResourceKind kind = ResourceKind::kScene;
  bool named_by_user = false;
  bool inflate_gzip = false;
  std::size_t max_bytes = kDefaultMaxInputBytes;  // the cap that applies. Unit: bytes.
};

struct Resource {
  ResourceRef ref;
  std::string bytes;
};

// True for the failures that are refusals of policy (outside the root, not a regular file, over
// a cap): readers report them as errors and stop; a url that names nothing is skipped for the
// next one (clause 4.5.2).
bool isRefusal(ErrorCode code);

class Resolver {
 public:
  virtual ~Resolver() = default;
  // Finds a resource without reading it. Fails with kRemote, kUnsupportedUrl, kOutsideRoot,
  // kNotFound, kNotRegularFile or kTooLarge (when the size is known before reading).
  virtual Result<ResourceRef> locate(const ResourceRequest& request) = 0;
  // Reads a located resource, within ref.max_bytes (checked before reading where the size is
  // known, and while reading), inflating gzip when asked.
  virtual Result<std::string> read(const ResourceRef& ref) = 0;
  // The identity key of a name (as ResourceRef::key): for the file a reader was handed as text.
  virtual std::string keyOf(const std::string& name) = 0;
  // locate, then read.
  Result<Resource> fetch(const ResourceRequest& request);
};

struct ResolverOptions {
  // When non-empty, every url (not named_by_user) must resolve inside this directory tree: after
  // "..", absolute paths, file: urls and symbolic links are resolved. For untrusted input.
  std::string root;
  // Cap on a resource's size, and on what a gzip stream may inflate to. Unit: bytes.
  std::size_t max_bytes = kDefaultMaxInputBytes;
  // Called with the path of every file opened for reading (an audit trail; the tests use it to
  // show that nothing outside the root is read). May be empty.
  std::function<void(const std::string& path)> on_open;
};

// Reads local files. Never opens a FIFO, device, socket or directory named by a url; refuses a
// file over the cap from its size before reading it; never fetches a network url.
class FileResolver final : public Resolver {
 public:
  explicit FileResolver(ResolverOptions options = {});
  Result<ResourceRef> locate(const ResourceRequest& request) override;
  Result<std::string> read(const ResourceRef& ref) override;
  std::string keyOf(const std::string& name) override;
  // The canonical root directory, or "" when there is none.
  const std::string& root() const { return root_; }
  std::size_t maxBytes() const { return options_.max_bytes; }

 private:
  ResolverOptions options_;
  std::string root_;
};

// Serves named byte strings. Names are paths ("lib/parts.wrl", "/abs/x.png"); urls resolve
// against them as against a file system without links. The root confines as FileResolver's does.
class MemoryResolver final : public Resolver {
 public:
  explicit MemoryResolver(ResolverOptions options = {});
  void add(const std::string& name, std::string bytes);
  Result<ResourceRef> locate(const ResourceRequest& request) override;
  Result<std::string> read(const ResourceRef& ref) override;
  std::string keyOf(const std::string& name) override;
  // How many resources were read (tests check that a refused url was not).
  std::size_t reads() const { return reads_; }

 private:
  ResolverOptions options_;
  std::string root_;
  std::map<std::string, std::string> files_;
  std::size_t reads_ = 0;
};

// A FileResolver with no root and the default cap: for callers that were given no resolver.
std::shared_ptr<Resolver> defaultFileResolver();

// The directory part of a resolved name ("" for a bare name), to use as ResourceRequest::base_dir
// for the urls inside it.
std::string directoryOf(const std::string& name);

}  // namespace iface
