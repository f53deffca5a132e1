#include "iface/base/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>
#include <utility>

namespace iface {

namespace {

// The files this process has read (device and inode): writeFile refuses to replace one of them,
// so that `-o` naming an input never destroys that input.
struct ReadFiles {
  std::mutex mutex;
  std::set<std::pair<dev_t, ino_t>> ids;
};
ReadFiles& readFiles() {
  static ReadFiles r;
  return r;
}

void noteRead(std::FILE* f) { noteInputFile(fileno(f)); }

bool wasRead(const struct stat& st) {
  ReadFiles& r = readFiles();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.ids.count({st.st_dev, st.st_ino}) != 0;
}

}  // namespace

void noteInputFile(int fd) {
  struct stat st {};
  if (fstat(fd, &st) != 0) return;
  ReadFiles& r = readFiles();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.ids.emplace(st.st_dev, st.st_ino);
}

bool isGzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

Result<std::string> gunzip(std::string_view compressed, std::size_t max_bytes, std::string_view limit) {
  z_stream zs{};
  // 15 + 32: zlib window of 32 KiB with automatic gzip/zlib header detection.
  if (inflateInit2(&zs, 15 + 32) != Z_OK) return Result<std::string>::failure("cannot initialise zlib");
  std::string out;
  out.resize(std::min<std::size_t>(max_bytes, std::max<std::size_t>(compressed.size() * 4, 1 << 16)));
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  zs.avail_in = static_cast<uInt>(compressed.size());
  std::size_t produced = 0;
  for (;;) {
    if (produced == out.size()) {
      if (out.size() >= max_bytes) {
        inflateEnd(&zs);
        return Result<std::string>::failure("gzip data inflates to more than " + std::to_string(max_bytes) +
                                            " bytes (" + std::string(limit) + ")");
      }
      out.resize(std::min(max_bytes, out.size() * 2));
    }
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    std::size_t room = out.size() - produced;
    zs.avail_out = static_cast<uInt>(std::min<std::size_t>(room, 1u << 30));
    uInt before = zs.avail_out;
    int rc = inflate(&zs, Z_NO_FLUSH);
    produced += before - zs.avail_out;
    if (rc == Z_STREAM_END) {
      if (zs.avail_in == 0) break;
      // Concatenated gzip members (RFC 1952 2.2): start the next one.
      if (!isGzip(std::string_view(reinterpret_cast<const char*>(zs.next_in), zs.avail_in))) break;
      inflateReset(&zs);
      continue;
    }
    if (rc == Z_BUF_ERROR && zs.avail_in == 0) {
      inflateEnd(&zs);
      return Result<std::string>::failure("gzip data is truncated");
    }
    if (rc != Z_OK && rc != Z_BUF_ERROR) {
      std::string msg = zs.msg ? zs.msg : "corrupt data";
      inflateEnd(&zs);
      return Result<std::string>::failure("gzip data is corrupt: " + msg);
    }
  }
  inflateEnd(&zs);
  out.resize(produced);
  return out;
}

std::string gzipCompress(std::string_view data) {
  z_stream zs{};
  // 15 + 16: gzip wrapper; level 6 is zlib's default balance.
  deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  std::string out;
  out.resize(deflateBound(&zs, static_cast<uLong>(data.size())) + 64);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

Result<std::string> readFile(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Result<std::string>::failure("is a directory");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Result<std::string>::failure(std::strerror(errno));
  noteRead(f);
  std::string data;
  std::size_t expected = 0;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    long size = std::ftell(f);
    if (size > 0) {
      if (static_cast<unsigned long>(size) > max_bytes) {
        std::fclose(f);
        return Result<std::string>::failure("file is larger than " + std::to_string(max_bytes) +
                                            " bytes (the input size cap)");
      }
      expected = static_cast<std::size_t>(size);
    }
    std::fseek(f, 0, SEEK_SET);
  }
  // Read straight into the string (one copy from the kernel); a file that grows or has no
  // known size (a pipe) is read on in chunks.
  data.resize(expected);
  std::size_t got = expected ? std::fread(data.data(), 1, expected, f) : 0;
  data.resize(got);
  char buf[1 << 16];
  for (;;) {
    std::size_t n = std::fread(buf, 1, sizeof buf, f);
    if (n == 0) break;
    if (data.size() + n > max_bytes) {
      std::fclose(f);
      return Result<std::string>::failure("file is larger than " + std::to_string(max_bytes) +
                                          " bytes (the input size cap)");
    }
    data.append(buf, n);
  }
  bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return Result<std::string>::failure("read error");
  return data;
}

Result<std::string> readMaybeGzipFile(const std::string& path, std::size_t max_bytes) {
  Result<std::string> raw = readFile(path, max_bytes);
  if (!raw.ok() || !isGzip(*raw)) return raw;
  return gunzip(*raw, max_bytes);
}

std::string writeFileTemporaryPrefix(const std::string& path) {
  return "." + std::filesystem::path(path).filename().string() + ".tmp-";
}

Result<void> writeFile(const std::string& path, std::string_view data) {
  return writeFile(path, std::vector<std::string_view>{data});
}

Result<void> writeFile(const std::string& path, const std::vector<std::string_view>& pieces) {
  auto failed = [&](const std::string& why) {
    return Result<void>::failure(ErrorCode::kIoError, "cannot write " + path + ": " + why);
  };
  struct stat st {};
  bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && !S_ISREG(st.st_mode))
    return failed("it exists and is not a regular file (a device, FIFO or directory is never replaced)");
  if (exists && wasRead(st)) return failed("it is also an input of this command (write the output to another file)");
  // The temporary file: a fresh name in the same directory (so that rename() is atomic), created
  // exclusively (mkstemp uses O_CREAT | O_EXCL): a file or symbolic link planted there is never
  // followed or overwritten.
  std::filesystem::path p(path);
  std::filesystem::path dir = p.parent_path().empty() ? std::filesystem::path(".") : p.parent_path();
  std::string tmp = (dir / (writeFileTemporaryPrefix(path) + "XXXXXX")).string();
  int fd = mkstemp(tmp.data());
  if (fd < 0) return failed(std::strerror(errno));
  // mkstemp makes the file 0600; give it the mode a new file gets (0666 less the umask), or the
  // mode of the file it replaces.
  mode_t mode = 0;
  if (exists) {
    mode = st.st_mode & 07777;
  } else {
    mode_t mask = umask(0);
    umask(mask);
    mode = 0666 & ~mask;
  }
  bool ok = fchmod(fd, mode) == 0;
  int err = ok ? 0 : errno;
  for (std::string_view data : pieces) {
    for (std::size_t done = 0; ok && done < data.size();) {
      ssize_t n = ::write(fd, data.data() + done, data.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        ok = false;
        err = n < 0 ? errno : ENOSPC;
        break;
      }
      done += static_cast<std::size_t>(n);
    }
  }
  // On the disk before the rename: a crash never leaves a short file under the final name.
  if (ok && fsync(fd) != 0) {
    ok = false;
    err = errno;
  }
  if (::close(fd) != 0 && ok) {
    ok = false;
    err = errno;
  }
  if (ok && ::rename(tmp.c_str(), path.c_str()) != 0) {
    ok = false;
    err = errno;
  }
  if (!ok) {
    ::unlink(tmp.c_str());
    return failed(std::strerror(err));
  }
  return Result<void>::success();
}

}  // namespace iface
