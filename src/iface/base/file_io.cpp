#include "iface/base/file_io.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace iface {

bool isGzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

Result<std::string> gunzip(std::string_view compressed, std::size_t max_bytes) {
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
                                            " bytes (the input size cap)");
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

std::string writeFile(const std::string& path, std::string_view data) {
  std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return std::string("cannot write ") + path + ": " + std::strerror(errno);
  bool ok = std::fwrite(data.data(), 1, data.size(), f) == data.size();
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    return "cannot write " + path + ": " + std::strerror(errno);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    return "cannot write " + path + ": " + ec.message();
  }
  return "";
}

}  // namespace iface
