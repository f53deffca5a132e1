#include "parsers/anim/live.h"

#include "iface/base/text.h"

namespace iface::anim {

bool runLiveCommand(Runtime& rt, std::string_view line, const std::string& source_name, std::uint32_t line_number,
                    DiagnosticSink& sink, const IncludeReader& reader) {
  std::size_t before = sink.errorCount();
  ScriptDesc desc = parseLiveCommand(line, source_name, line_number, sink, reader);
  if (sink.errorCount() != before) return false;
  std::vector<std::string> known = rt.groupNames();
  // Groups the runtime has already: not declared again (compileScript would see no conflict, but
  // the user should know the alpha was not changed).
  std::vector<GroupDesc> fresh;
  for (GroupDesc& g : desc.groups) {
    if (auto existing = rt.findGroup(g.name)) {
      if (rt.groupAlpha(*existing) != g.alpha)
        sink.warning(g.loc, "group '" + g.name + "' exists already (alpha " + formatDouble(rt.groupAlpha(*existing)) +
                                "); use 'alpha " + g.name + " A' to change its alpha");
      continue;
    }
    fresh.push_back(std::move(g));
  }
  desc.groups = std::move(fresh);
  std::optional<Script> script = compileScript(desc, rt.library(), sink, known);
  if (!script) return false;
  rt.load(*script);
  return true;
}

}  // namespace iface::anim
