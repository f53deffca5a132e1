// Result<T>: a value or an error (a code and a message). Used where a failure has no source
// position (file system errors, resource resolution); positioned failures go through
// DiagnosticSink, and the caller that knows the position turns a failed Result into one.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace iface {

// What kind of failure a Result carries, so that callers can decide without parsing messages
// (a url that names no file is skipped for the next one; one that leaves --root is an error).
enum class ErrorCode {
  kNone,            // success
  kFailed,          // a failure with no more specific code
  kNotFound,        // no such file or resource
  kOutsideRoot,     // the resource resolves outside the confinement directory (--root)
  kRemote,          // a network url (http, https, ftp): never fetched
  kUnsupportedUrl,  // a url of another scheme (data:, javascript:, urn: ...), or malformed
  kNotRegularFile,  // a directory, FIFO, device or socket: never read
  kTooLarge,        // over a size cap (bytes on disk or after gzip inflation)
  kIoError,         // open or read failed
  kCorrupt,         // the bytes are not what they should be (a broken gzip stream)
};

// "not found", "outside root", ...: the code's name in messages and --json output.
constexpr std::string_view errorCodeName(ErrorCode c) {
  switch (c) {
    case ErrorCode::kNone: return "none";
    case ErrorCode::kFailed: return "failed";
    case ErrorCode::kNotFound: return "not found";
    case ErrorCode::kOutsideRoot: return "outside root";
    case ErrorCode::kRemote: return "remote";
    case ErrorCode::kUnsupportedUrl: return "unsupported url";
    case ErrorCode::kNotRegularFile: return "not a regular file";
    case ErrorCode::kTooLarge: return "too large";
    case ErrorCode::kIoError: return "i/o error";
    case ErrorCode::kCorrupt: return "corrupt";
  }
  return "failed";
}

template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  static Result failure(std::string message) { return failure(ErrorCode::kFailed, std::move(message)); }
  static Result failure(ErrorCode code, std::string message) {
    Result r;
    r.code_ = code == ErrorCode::kNone ? ErrorCode::kFailed : code;
    r.error_ = std::move(message);
    return r;
  }
  // The failure of another Result, carried over with its code and message.
  template <class U>
  static Result failureOf(const Result<U>& other) {
    return failure(other.code(), other.error());
  }
  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  T& value() { return *value_; }
  const T& value() const { return *value_; }
  T& operator*() { return *value_; }
  const T& operator*() const { return *value_; }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  const std::string& error() const { return error_; }
  ErrorCode code() const { return ok() ? ErrorCode::kNone : code_; }

 private:
  Result() = default;
  std::optional<T> value_;
  ErrorCode code_ = ErrorCode::kNone;
  std::string error_;
};

}  // namespace iface
