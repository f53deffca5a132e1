#include "iface/scene/resources.h"

namespace iface {

namespace {

// Where the url field was written: its entry's position, else the node's.
SourceLoc urlLoc(const Node& node) {
  int i = node.findField("url");
  if (i >= 0)
    if (const FieldEntry* e = node.entry(static_cast<std::uint32_t>(i)); e && e->loc.file != 0) return e->loc;
  return node.loc;
}

}  // namespace

std::optional<UrlFetched> fetchUrlField(const Node& node, const UrlFieldRequest& request, Resolver& resolver,
                                        DiagnosticSink& sink, std::string* why) {
  if (node.findField("url") < 0) return std::nullopt;
  SourceLoc at = urlLoc(node);
  std::string base = at.file != 0 ? directoryOf(fileName(at.file)) : request.fallback_base_dir;
  std::string tried;
  for (const std::string& url : node.value("url").strings()) {
    const std::string what = node.type->name + " url '" + url + "'";
    ResourceRequest req;
    req.url = url;
    req.base_dir = base;
    req.kind = request.kind;
    req.max_bytes = request.max_bytes;
    Result<ResourceRef> ref = resolver.locate(req);
    if (!ref) {
      if (isRefusal(ref.code())) {
        sink.error(at, what + " " + ref.error());
        return std::nullopt;
      }
      tried += (tried.empty() ? "" : "; ") + ("'" + url + "' " + ref.error());
      continue;
    }
    if (request.have && request.have(ref->key)) return UrlFetched{url, std::move(*ref), {}, true};
    Result<std::string> bytes = resolver.read(*ref);
    if (!bytes) {
      if (isRefusal(bytes.code())) {
        sink.error(at, what + " " + bytes.error());
        return std::nullopt;
      }
      tried += (tried.empty() ? "" : "; ") + ("'" + url + "' cannot be read: " + bytes.error());
      continue;
    }
    if (request.accept && !request.accept(*ref, *bytes)) continue;
    return UrlFetched{url, std::move(*ref), std::move(*bytes), false};
  }
  if (why) *why = tried;
  return std::nullopt;
}

std::optional<UrlFetched> fetchAudioClip(const Node& clip, Resolver& resolver, DiagnosticSink& sink) {
  UrlFieldRequest req;
  req.kind = ResourceKind::kAudio;
  std::size_t errors = sink.errorCount();
  std::string why;
  std::optional<UrlFetched> got = fetchUrlField(clip, req, resolver, sink, &why);
  if (!got && sink.errorCount() == errors && !clip.value("url").strings().empty())
    sink.warning(urlLoc(clip), clip.type->name + ": no url could be read (" + why + ")");
  return got;
}

}  // namespace iface
