#include "parsers/anim/load.h"

#include <filesystem>

#include "iface/base/file_io.h"
#include "parsers/anim/action_parser.h"
#include "parsers/anim/expression_parser.h"

namespace iface::anim {

namespace {

// Cap on the size of an animation text file. Unit: bytes (64 MiB: far beyond any hand-written
// script, small enough to refuse a mistaken binary).
constexpr std::size_t kMaxAnimFileBytes = std::size_t{64} << 20;

std::optional<std::string> readOrReport(const std::string& path, DiagnosticSink& sink) {
  Result<std::string> text = readFile(path, kMaxAnimFileBytes);
  if (!text) {
    sink.error(SourceLoc{internFileName(path), 0, 0}, "cannot read: " + text.error());
    return std::nullopt;
  }
  return std::move(*text);
}

}  // namespace

bool loadExpressions(std::string_view text, const std::string& file_name, ExpressionTable& table,
                     DiagnosticSink& sink) {
  std::size_t before = sink.errorCount();
  ExpressionSetDesc set = parseExpressionSet(text, file_name, sink);
  table.add(set, sink);
  return sink.errorCount() == before;
}

bool loadExpressionFile(const std::string& path, ExpressionTable& table, DiagnosticSink& sink) {
  auto text = readOrReport(path, sink);
  return text && loadExpressions(*text, path, table, sink);
}

bool loadActions(std::string_view text, const std::string& file_name, const ExpressionTable& table,
                 ActionLibrary& library, DiagnosticSink& sink) {
  std::size_t before = sink.errorCount();
  std::vector<ActionDesc> actions = parseActions(text, file_name, sink);
  library.add(actions, table, sink);
  return sink.errorCount() == before;
}

bool loadActionFile(const std::string& path, const ExpressionTable& table, ActionLibrary& library,
                    DiagnosticSink& sink) {
  auto text = readOrReport(path, sink);
  return text && loadActions(*text, path, table, library, sink);
}

IncludeReader fileIncludeReader() {
  return [](const std::string& path, const std::string& including_file) -> Result<IncludedFile> {
    namespace fs = std::filesystem;
    fs::path p(path);
    if (p.is_relative()) p = fs::path(including_file).parent_path() / p;
    std::string name = p.lexically_normal().string();
    Result<std::string> text = readFile(name, kMaxAnimFileBytes);
    if (!text) return Result<IncludedFile>::failure(text.error());
    return IncludedFile{name, std::move(*text)};
  };
}

std::optional<Script> loadScript(std::string_view text, const std::string& file_name, const ActionLibrary& library,
                                 DiagnosticSink& sink, const IncludeReader& reader) {
  std::size_t before = sink.errorCount();
  ScriptDesc desc = parseScript(text, file_name, sink, reader);
  std::optional<Script> script = compileScript(desc, library, sink);
  if (sink.errorCount() != before) return std::nullopt;
  return script;
}

std::optional<Script> loadScriptFile(const std::string& path, const ActionLibrary& library, DiagnosticSink& sink) {
  auto text = readOrReport(path, sink);
  if (!text) return std::nullopt;
  return loadScript(*text, path, library, sink, fileIncludeReader());
}

std::optional<Animation> loadAnimation(std::vector<std::string> ble_names, const AnimationFiles& files,
                                       DiagnosticSink& sink) {
  std::size_t before = sink.errorCount();
  Animation anim;
  anim.expressions = ExpressionTable(std::move(ble_names));
  for (const std::string& f : files.expression_files) loadExpressionFile(f, anim.expressions, sink);
  auto library = std::make_shared<ActionLibrary>(anim.expressions);
  for (const std::string& f : files.action_files) loadActionFile(f, anim.expressions, *library, sink);
  if (!files.script_file.empty()) anim.script = loadScriptFile(files.script_file, *library, sink);
  anim.library = std::move(library);
  if (sink.errorCount() != before) return std::nullopt;
  return anim;
}

}  // namespace iface::anim
