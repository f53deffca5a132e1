// Live control of a Runtime by text commands, one line at a time (Wey & Zuffo 2000, section 5:
// "any program that uses CG humans as its user interface ... can use InterFace to render the
// facial expressions"). `iface live` reads stdin lines into a LiveInput and prints a frame of
// weights per tick; any program can drive the face through a pipe.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "iface/anim/runtime.h"
#include "iface/base/diagnostics.h"
#include "parsers/anim/script_parser.h"

namespace iface::anim {

// Parses one command line (script statement syntax; `now`, `+T` and commands without `at` count
// from rt.time(); plain `at T` from the runtime's time 0) and schedules it on the runtime:
// `group` declares a group (an existing group is left as it is, with a warning), commands are
// queued and take effect at the next advance at or after their time (a time already past: at once).
// Names are resolved against the runtime's library and groups. On any error nothing is scheduled
// and false is returned.
bool runLiveCommand(Runtime& rt, std::string_view line, const std::string& source_name, std::uint32_t line_number,
                    DiagnosticSink& sink, const IncludeReader& reader = {});

// Numbers the lines for diagnostics ("<stdin>:12:7: error: ...").
class LiveInput {
 public:
  explicit LiveInput(Runtime& rt, std::string source_name = "<stdin>", IncludeReader reader = {})
      : rt_(rt), source_name_(std::move(source_name)), reader_(std::move(reader)) {}
  // One line of input (without its line end). Returns false when it had an error (reported).
  bool line(std::string_view text, DiagnosticSink& sink) {
    return runLiveCommand(rt_, text, source_name_, ++line_number_, sink, reader_);
  }

 private:
  Runtime& rt_;
  std::string source_name_;
  IncludeReader reader_;
  std::uint32_t line_number_ = 0;
};

}  // namespace iface::anim
