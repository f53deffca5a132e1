#include "iface/base/resolver.h"

#include "iface/base/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace iface {

namespace fs = std::filesystem;

std::string_view resourceKindName(ResourceKind kind) {
  switch (kind) {
    case ResourceKind::kScene: return "scene";
    case ResourceKind::kInline: return "Inline";
    case ResourceKind::kExternProto: return "EXTERNPROTO";
    case ResourceKind::kTexture: return "texture";
    case ResourceKind::kAudio: return "sound";
    case ResourceKind::kAnimation: return "animation";
    case ResourceKind::kInclude: return "include";
  }
  return "resource";
}

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// RFC 3986 2.1 percent-decoding ("my%20file.wrl").
std::string percentDecode(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hexValue(s[i + 1]) >= 0 && hexValue(s[i + 2]) >= 0) {
      out += static_cast<char>(hexValue(s[i + 1]) * 16 + hexValue(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string capMessage(std::size_t cap) {
  return "is larger than " + std::to_string(cap) + " bytes (the input size cap)";
}

std::size_t effectiveCap(std::size_t resolver_cap, std::size_t request_cap) {
  return request_cap == 0 ? resolver_cap : std::min(resolver_cap, request_cap);
}

// The path a request names, before confinement: a url's path joined to the base directory, or
// the user's path as given. Fails for urls that name no local file.
Result<std::string> requestedPath(const ResourceRequest& r, std::string* fragment) {
  if (r.named_by_user) {
    if (r.url.empty()) return Result<std::string>::failure(ErrorCode::kNotFound, "is an empty path");
    return r.url;
  }
  ParsedUrl u = parseUrl(r.url);
  switch (u.kind) {
    case ParsedUrl::Kind::kRemote:
      return Result<std::string>::failure(ErrorCode::kRemote, "is a network url (remote urls are never fetched)");
    case ParsedUrl::Kind::kUrn:
    case ParsedUrl::Kind::kOther:
      return Result<std::string>::failure(ErrorCode::kUnsupportedUrl, "names no local file");
    case ParsedUrl::Kind::kPath: break;
  }
  *fragment = u.fragment;
  fs::path p(u.path);
  if (p.is_relative() && !r.base_dir.empty()) p = fs::path(r.base_dir) / p;
  return p.lexically_normal().string();
}

// True when `path` lies inside `root` (both normalised the same way).
bool within(const fs::path& path, const fs::path& root) {
  fs::path rel = path.lexically_relative(root);
  if (rel.empty()) return false;
  auto first = rel.begin();
  return first == rel.end() || (*first != ".." && !rel.is_absolute());
}

std::string typeName(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// Whether a file of this type may be read for the request: only regular files for urls; the
// user may also name a pipe or a character device (read within the cap), never a directory.
bool readable(mode_t mode, bool named_by_user) {
  if (S_ISREG(mode)) return true;
  return named_by_user && (S_ISFIFO(mode) || S_ISCHR(mode));
}

Result<std::string> notRegular(mode_t mode) {
  return Result<std::string>::failure(ErrorCode::kNotRegularFile,
                                      "is " + typeName(mode) + ", not a regular file");
}

Result<std::string> finish(std::string data, const ResourceRef& ref) {
  if (!ref.inflate_gzip || !isGzip(data)) return data;
  Result<std::string> inflated = gunzip(data, ref.max_bytes);
  if (!inflated) {
    ErrorCode code = inflated.error().find("size cap") != std::string::npos ? ErrorCode::kTooLarge : ErrorCode::kCorrupt;
    return Result<std::string>::failure(code, inflated.error());
  }
  return inflated;
}

}  // namespace

ParsedUrl parseUrl(std::string_view url) {
  ParsedUrl out;
  while (!url.empty() && std::isspace(static_cast<unsigned char>(url.front()))) url.remove_prefix(1);
  while (!url.empty() && std::isspace(static_cast<unsigned char>(url.back()))) url.remove_suffix(1);
  out.text = std::string(url);
  std::size_t colon = url.find(':');
  std::size_t slash = url.find('/');
  // A scheme is two or more characters before the first ':' (one letter is a drive, "c:/x");
  // a ':' after the first '/' belongs to the path.
  bool has_scheme = colon != std::string_view::npos && colon > 1 && (slash == std::string_view::npos || colon < slash);
  std::string_view rest = url;
  if (has_scheme) {
    out.scheme = lower(url.substr(0, colon));
    rest = url.substr(colon + 1);
    if (out.scheme == "http" || out.scheme == "https" || out.scheme == "ftp") {
      out.kind = ParsedUrl::Kind::kRemote;
      return out;
    }
    if (out.scheme == "urn") {
      out.kind = ParsedUrl::Kind::kUrn;
      return out;
    }
    if (out.scheme != "file") return out;  // kOther
    // RFC 8089: file:///abs and file:/abs name local paths; file://host/... another machine
    // (only an empty host or "localhost" is this one).
    if (rest.substr(0, 2) == "//") {
      rest.remove_prefix(2);
      std::size_t end = rest.find('/');
      std::string_view host = rest.substr(0, end);
      if (!host.empty() && lower(host) != "localhost") return out;
      rest = end == std::string_view::npos ? std::string_view() : rest.substr(end);
    }
  }
  std::size_t hash = rest.find('#');
  if (hash != std::string_view::npos) {
    out.fragment = std::string(rest.substr(hash + 1));
    rest = rest.substr(0, hash);
  }
  out.path = percentDecode(rest);
  // A NUL would cut the path short at the system call: such a url names no file.
  if (out.path.empty() || out.path.find('\0') != std::string::npos) return out;
  out.kind = ParsedUrl::Kind::kPath;
  return out;
}

bool isRefusal(ErrorCode code) {
  return code == ErrorCode::kOutsideRoot || code == ErrorCode::kNotRegularFile || code == ErrorCode::kTooLarge;
}

Result<Resource> Resolver::fetch(const ResourceRequest& request) {
  Result<ResourceRef> ref = locate(request);
  if (!ref) return Result<Resource>::failureOf(ref);
  Result<std::string> bytes = read(*ref);
  if (!bytes) return Result<Resource>::failureOf(bytes);
  return Resource{std::move(*ref), std::move(*bytes)};
}

std::string directoryOf(const std::string& name) {
  fs::path p(name);
  return p.has_parent_path() ? p.parent_path().string() : std::string();
}

// ---------------------------------------------------------------- FileResolver

FileResolver::FileResolver(ResolverOptions options) : options_(std::move(options)) {
  if (!options_.root.empty()) {
    std::error_code ec;
    fs::path canon = fs::weakly_canonical(options_.root, ec);
    root_ = ec ? fs::path(options_.root).lexically_normal().string() : canon.string();
    // "/jail/" and "/jail" are one root.
    while (root_.size() > 1 && root_.back() == '/') root_.pop_back();
  }
}

std::string FileResolver::keyOf(const std::string& name) {
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(name, ec);
  return ec ? fs::path(name).lexically_normal().string() : canon.string();
}

Result<ResourceRef> FileResolver::locate(const ResourceRequest& request) {
  ResourceRef ref;
  Result<std::string> path = requestedPath(request, &ref.fragment);
  if (!path) return Result<ResourceRef>::failureOf(path);
  ref.url = request.url;
  ref.name = *path;
  ref.kind = request.kind;
  ref.named_by_user = request.named_by_user;
  ref.inflate_gzip = request.inflate_gzip;
  ref.max_bytes = effectiveCap(options_.max_bytes, request.max_bytes);
  // The canonical path has every symbolic link and ".." resolved: the root is checked on it, and
  // it is what gets opened, so a link cannot lead out between the check and the read.
  ref.key = keyOf(*path);
  if (!root_.empty() && !request.named_by_user && !within(fs::path(ref.key), fs::path(root_)))
    return Result<ResourceRef>::failure(ErrorCode::kOutsideRoot, "resolves outside the --root directory " + root_);
  struct stat st {};
  if (::stat((request.named_by_user ? ref.name : ref.key).c_str(), &st) != 0) {
    int err = errno;
    if (err == ENOENT || err == ENOTDIR) return Result<ResourceRef>::failure(ErrorCode::kNotFound, "does not exist");
    return Result<ResourceRef>::failure(ErrorCode::kIoError, std::strerror(err));
  }
  if (!readable(st.st_mode, request.named_by_user)) return Result<ResourceRef>::failureOf(notRegular(st.st_mode));
  if (S_ISREG(st.st_mode) && static_cast<std::uintmax_t>(st.st_size) > ref.max_bytes)
    return Result<ResourceRef>::failure(ErrorCode::kTooLarge, capMessage(ref.max_bytes));
  return ref;
}

Result<std::string> FileResolver::read(const ResourceRef& ref) {
  if (!root_.empty() && !ref.named_by_user && !within(fs::path(ref.key), fs::path(root_)))
    return Result<std::string>::failure(ErrorCode::kOutsideRoot, "resolves outside the --root directory " + root_);
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer (forever). The mode
  // is checked on the open descriptor, so a file swapped for a FIFO after locate is still refused.
  // O_NOFOLLOW: the key is canonical, so a link at its last component was planted since.
  int flags = O_RDONLY | O_CLOEXEC | O_NOFOLLOW;
  if (!ref.named_by_user) flags |= O_NONBLOCK;
  // A path the user named is opened as given ("/dev/stdin" is a link to a pipe, not a name).
  const std::string& open_path = ref.named_by_user ? ref.name : ref.key;
  if (ref.named_by_user) flags &= ~O_NOFOLLOW;
  int fd = ::open(open_path.c_str(), flags);
  if (fd < 0) {
    int err = errno;
    if (err == ENOENT) return Result<std::string>::failure(ErrorCode::kNotFound, "does not exist");
    if (err == ELOOP) return Result<std::string>::failure(ErrorCode::kOutsideRoot, "became a symbolic link while being read");
    return Result<std::string>::failure(ErrorCode::kIoError, std::string("cannot be opened: ") + std::strerror(err));
  }
  if (options_.on_open) options_.on_open(open_path);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    int err = errno;
    ::close(fd);
    return Result<std::string>::failure(ErrorCode::kIoError, std::strerror(err));
  }
  if (!readable(st.st_mode, ref.named_by_user)) {
    ::close(fd);
    return notRegular(st.st_mode);
  }
  noteInputFile(fd);  // never replaced by this run's outputs (writeFile)
  std::string data;
  if (S_ISREG(st.st_mode)) {
    if (static_cast<std::uintmax_t>(st.st_size) > ref.max_bytes) {
      ::close(fd);
      return Result<std::string>::failure(ErrorCode::kTooLarge, capMessage(ref.max_bytes));
    }
    data.reserve(static_cast<std::size_t>(st.st_size));
  }
  if (!ref.named_by_user) {
    // Back to blocking reads: a regular file never waits, and EAGAIN must not end it early.
    int fl = ::fcntl(fd, F_GETFL);
    if (fl >= 0) ::fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
  }
  // Read in chunks up to one byte past the cap: a file that grows, or a pipe, stops at the cap.
  char buf[1 << 16];
  for (;;) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      int err = errno;
      ::close(fd);
      return Result<std::string>::failure(ErrorCode::kIoError, std::string("read error: ") + std::strerror(err));
    }
    if (n == 0) break;
    if (data.size() + static_cast<std::size_t>(n) > ref.max_bytes) {
      ::close(fd);
      return Result<std::string>::failure(ErrorCode::kTooLarge, capMessage(ref.max_bytes));
    }
    data.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return finish(std::move(data), ref);
}

std::shared_ptr<Resolver> defaultFileResolver() {
  static const std::shared_ptr<Resolver> instance = std::make_shared<FileResolver>();
  return instance;
}

// ---------------------------------------------------------------- MemoryResolver

namespace {
std::string normalName(const std::string& name) { return fs::path(name).lexically_normal().generic_string(); }
}  // namespace

MemoryResolver::MemoryResolver(ResolverOptions options) : options_(std::move(options)) {
  if (!options_.root.empty()) {
    root_ = normalName(options_.root);
    while (root_.size() > 1 && root_.back() == '/') root_.pop_back();
  }
}

void MemoryResolver::add(const std::string& name, std::string bytes) { files_[normalName(name)] = std::move(bytes); }

std::string MemoryResolver::keyOf(const std::string& name) { return normalName(name); }

Result<ResourceRef> MemoryResolver::locate(const ResourceRequest& request) {
  ResourceRef ref;
  Result<std::string> path = requestedPath(request, &ref.fragment);
  if (!path) return Result<ResourceRef>::failureOf(path);
  ref.url = request.url;
  ref.name = normalName(*path);
  ref.key = ref.name;
  ref.kind = request.kind;
  ref.named_by_user = request.named_by_user;
  ref.inflate_gzip = request.inflate_gzip;
  ref.max_bytes = effectiveCap(options_.max_bytes, request.max_bytes);
  if (!root_.empty() && !request.named_by_user && !within(fs::path(ref.key), fs::path(root_)))
    return Result<ResourceRef>::failure(ErrorCode::kOutsideRoot, "resolves outside the --root directory " + root_);
  auto it = files_.find(ref.key);
  if (it == files_.end()) return Result<ResourceRef>::failure(ErrorCode::kNotFound, "does not exist");
  if (it->second.size() > ref.max_bytes)
    return Result<ResourceRef>::failure(ErrorCode::kTooLarge, capMessage(ref.max_bytes));
  return ref;
}

Result<std::string> MemoryResolver::read(const ResourceRef& ref) {
  auto it = files_.find(ref.key);
  if (it == files_.end()) return Result<std::string>::failure(ErrorCode::kNotFound, "does not exist");
  if (it->second.size() > ref.max_bytes)
    return Result<std::string>::failure(ErrorCode::kTooLarge, capMessage(ref.max_bytes));
  ++reads_;
  return finish(it->second, ref);
}

}  // namespace iface
