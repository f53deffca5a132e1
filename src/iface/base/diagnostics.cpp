#include "iface/base/diagnostics.h"

#include <deque>
#include <mutex>
#include <unordered_map>

namespace iface {

namespace {
struct FileTable {
  std::mutex mutex;
  std::deque<std::string> names{"<unknown>"};
  std::unordered_map<std::string, FileId> index{{"<unknown>", 0}};
};
FileTable& fileTable() {
  static FileTable table;
  return table;
}
}  // namespace

FileId internFileName(std::string_view name) {
  FileTable& t = fileTable();
  std::lock_guard<std::mutex> lock(t.mutex);
  auto it = t.index.find(std::string(name));
  if (it != t.index.end()) return it->second;
  FileId id = static_cast<FileId>(t.names.size());
  t.names.emplace_back(name);
  t.index.emplace(std::string(name), id);
  return id;
}

const std::string& fileName(FileId id) {
  FileTable& t = fileTable();
  std::lock_guard<std::mutex> lock(t.mutex);
  if (id >= t.names.size()) return t.names.front();
  return t.names[id];  // deque: references stay valid as the table grows
}

std::string formatDiagnostic(const Diagnostic& d) {
  std::string out;
  if (d.loc.file != 0 || d.loc.valid()) {
    out += fileName(d.loc.file);
    if (d.loc.valid()) {
      out += ':';
      out += std::to_string(d.loc.line);
      out += ':';
      out += std::to_string(d.loc.col);
    }
    out += ": ";
  }
  switch (d.severity) {
    case Severity::kError: out += "error: "; break;
    case Severity::kWarning: out += "warning: "; break;
    case Severity::kNote: out += "note: "; break;
  }
  out += d.message;
  return out;
}

std::size_t DiagnosticSink::demoteErrorsSince(std::size_t from, const std::string& suffix, std::string_view keep) {
  std::size_t n = 0;
  for (std::size_t i = from; i < diags_.size(); ++i) {
    Diagnostic& d = diags_[i];
    if (d.severity != Severity::kError) continue;
    if (!keep.empty() && d.message.find(keep) != std::string::npos) continue;
    d.severity = Severity::kWarning;
    d.message += suffix;
    --errors_;
    ++warnings_;
    ++n;
  }
  return n;
}

void DiagnosticSink::report(Severity s, SourceLoc loc, std::string message) {
  if (s == Severity::kError) {
    ++errors_;
    if (errors_ > error_limit_) return;
    if (errors_ == error_limit_) {
      diags_.push_back({s, loc, std::move(message)});
      diags_.push_back({Severity::kNote, loc, "too many errors; stopping"});
      return;
    }
  } else if (s == Severity::kWarning) {
    ++warnings_;
    // Warnings are bounded too, so hostile input cannot grow the list without limit.
    if (warnings_ > error_limit_ * 10) return;
  }
  diags_.push_back({s, loc, std::move(message)});
}

void DiagnosticSink::clear() {
  diags_.clear();
  errors_ = warnings_ = 0;
}

void DiagnosticSink::append(const DiagnosticSink& other) {
  for (const Diagnostic& d : other.diags_) diags_.push_back(d);
  errors_ += other.errors_;
  warnings_ += other.warnings_;
}

std::string DiagnosticSink::formatAll() const {
  std::string out;
  for (const Diagnostic& d : diags_) {
    out += formatDiagnostic(d);
    out += '\n';
  }
  return out;
}

}  // namespace iface
