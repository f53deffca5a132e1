#include "parsers/anim/load.h"

#include "iface/base/file_io.h"
#include "parsers/anim/action_parser.h"
#include "parsers/anim/expression_parser.h"

namespace iface::anim {

namespace {

// Cap on the size of an animation text file. Unit: bytes (64 MiB: far beyond any hand-written
// script, small enough to refuse a mistaken binary).
constexpr std::size_t kMaxAnimFileBytes = std::size_t{64} << 20;

std::optional<std::string> readOrReport(const std::string& path, DiagnosticSink& sink, Resolver* resolver = nullptr) {
  ResourceRequest req;
  req.url = path;
  req.kind = ResourceKind::kAnimation;
  req.named_by_user = true;
  req.max_bytes = kMaxAnimFileBytes;
  Result<Resource> text = (resolver ? *resolver : *defaultFileResolver()).fetch(req);
  if (!text) {
    sink.error(SourceLoc{internFileName(path), 0, 0}, "cannot read: it " + text.error());
    return std::nullopt;
  }
  return std::move(text->bytes);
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

IncludeReader resolverIncludeReader(std::shared_ptr<Resolver> resolver) {
  if (!resolver) resolver = defaultFileResolver();
  return [resolver](const std::string& path, const std::string& including_file) -> Result<IncludedFile> {
    ResourceRequest req;
    req.url = path;
    req.base_dir = directoryOf(including_file);
    req.kind = ResourceKind::kInclude;
    req.max_bytes = kMaxAnimFileBytes;
    Result<Resource> text = resolver->fetch(req);
    if (!text) return Result<IncludedFile>::failureOf(text);
    return IncludedFile{text->ref.name, std::move(text->bytes)};
  };
}

IncludeReader fileIncludeReader() { return resolverIncludeReader(defaultFileResolver()); }

std::optional<Script> loadScript(std::string_view text, const std::string& file_name, const ActionLibrary& library,
                                 DiagnosticSink& sink, const IncludeReader& reader) {
  std::size_t before = sink.errorCount();
  ScriptDesc desc = parseScript(text, file_name, sink, reader);
  std::optional<Script> script = compileScript(desc, library, sink);
  if (sink.errorCount() != before) return std::nullopt;
  return script;
}

std::optional<Script> loadScriptFile(const std::string& path, const ActionLibrary& library, DiagnosticSink& sink,
                                     std::shared_ptr<Resolver> resolver) {
  auto text = readOrReport(path, sink, resolver.get());
  if (!text) return std::nullopt;
  return loadScript(*text, path, library, sink, resolverIncludeReader(std::move(resolver)));
}

std::optional<Animation> loadAnimation(std::vector<std::string> ble_names, const AnimationFiles& files,
                                       DiagnosticSink& sink, std::shared_ptr<Resolver> resolver_ptr) {
  std::size_t before = sink.errorCount();
  Animation anim;
  anim.expressions = ExpressionTable(std::move(ble_names));
  Resolver* resolver = resolver_ptr.get();
  for (const std::string& f : files.expression_files)
    if (auto text = readOrReport(f, sink, resolver)) loadExpressions(*text, f, anim.expressions, sink);
  auto library = std::make_shared<ActionLibrary>(anim.expressions);
  for (const std::string& f : files.action_files)
    if (auto text = readOrReport(f, sink, resolver)) loadActions(*text, f, anim.expressions, *library, sink);
  if (!files.script_file.empty()) anim.script = loadScriptFile(files.script_file, *library, sink, resolver_ptr);
  anim.library = std::move(library);
  if (sink.errorCount() != before) return std::nullopt;
  return anim;
}

}  // namespace iface::anim
