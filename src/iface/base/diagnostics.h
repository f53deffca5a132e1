// Diagnostics: errors and warnings with a source position, collected by a sink.
// No exception crosses the public API; parsers report here and keep going where they can.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace iface {

// Interned file name; index 0 is "<unknown>". Names live for the whole process.
using FileId = std::uint32_t;
FileId internFileName(std::string_view name);
const std::string& fileName(FileId id);

// A position in a source file. line and col are 1-based; col counts UTF-8 code points
// (a tab is one column). line == 0 means "no position".
struct SourceLoc {
  FileId file = 0;
  std::uint32_t line = 0;
  std::uint32_t col = 0;
  bool valid() const { return line != 0; }
  friend bool operator==(const SourceLoc&, const SourceLoc&) = default;
};

enum class Severity : std::uint8_t { kNote, kWarning, kError };

struct Diagnostic {
  Severity severity = Severity::kError;
  SourceLoc loc;
  std::string message;
};

// "FILE:LINE:COL: error: MESSAGE" (the position part is left out when loc is not valid).
std::string formatDiagnostic(const Diagnostic& d);

// Collects diagnostics. Not thread-safe: one sink per parse.
class DiagnosticSink {
 public:
  // The sink stops recording errors (but keeps counting them) after this many; the parser uses
  // tooManyErrors() to stop early on hopeless input. Unit: diagnostics.
  static constexpr std::size_t kDefaultErrorLimit = 100;

  void report(Severity s, SourceLoc loc, std::string message);
  void error(SourceLoc loc, std::string message) { report(Severity::kError, loc, std::move(message)); }
  void warning(SourceLoc loc, std::string message) { report(Severity::kWarning, loc, std::move(message)); }
  void note(SourceLoc loc, std::string message) { report(Severity::kNote, loc, std::move(message)); }

  std::size_t errorCount() const { return errors_; }
  std::size_t warningCount() const { return warnings_; }
  bool hasErrors() const { return errors_ != 0; }
  bool tooManyErrors() const { return errors_ >= error_limit_; }
  void setErrorLimit(std::size_t n) { error_limit_ = n; }

  const std::vector<Diagnostic>& diagnostics() const { return diags_; }
  // Turns the errors recorded at index `from` of diagnostics() and after into warnings, each
  // message followed by `suffix`, except those whose message contains `keep` (when non-empty).
  // Returns how many were turned. For lenient readers that skip what they cannot read.
  std::size_t demoteErrorsSince(std::size_t from, const std::string& suffix, std::string_view keep = {});
  void clear();
  // Appends everything from another sink (used when a nested file is parsed with its own sink).
  void append(const DiagnosticSink& other);
  // Writes every diagnostic, formatted, one per line.
  std::string formatAll() const;

 private:
  std::vector<Diagnostic> diags_;
  std::size_t errors_ = 0;
  std::size_t warnings_ = 0;
  std::size_t error_limit_ = kDefaultErrorLimit;
};

}  // namespace iface
