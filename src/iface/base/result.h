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
class Result;

// What every Result holds besides its value: the failure's code and message, and the ways to
// make one.
template <class Derived>
class ResultFailure {
 public:
  static Derived failure(std::string message) { return failure(ErrorCode::kFailed, std::move(message)); }
  static Derived failure(ErrorCode code, std::string message) {
    Derived r;
    r.code_ = code == ErrorCode::kNone ? ErrorCode::kFailed : code;
    r.error_ = std::move(message);
    return r;
  }
  // The failure of another Result, carried over with its code and message.
  template <class U>
  static Derived failureOf(const Result<U>& other) {
    return failure(other.code(), other.error());
  }
  const std::string& error() const { return error_; }

 protected:
  ErrorCode code_ = ErrorCode::kNone;
  std::string error_;
};

template <class T>
class Result : public ResultFailure<Result<T>> {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  T& value() { return *value_; }
  const T& value() const { return *value_; }
  T& operator*() { return *value_; }
  const T& operator*() const { return *value_; }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  ErrorCode code() const { return ok() ? ErrorCode::kNone : this->code_; }

 private:
  friend class ResultFailure<Result<T>>;
  Result() = default;
  std::optional<T> value_;
};

// The same for an operation that gives nothing back but success: a default-made Result<void>
// is a success. The library's functions that can fail return a Result (or report positioned
// diagnostics to a DiagnosticSink, for input files: docs/embedding.md, "Errors").
template <>
class [[nodiscard]] Result<void> : public ResultFailure<Result<void>> {
 public:
  Result() = default;
  static Result success() { return Result(); }
  bool ok() const { return code_ == ErrorCode::kNone; }
  explicit operator bool() const { return ok(); }
  ErrorCode code() const { return code_; }
};

}  // namespace iface
