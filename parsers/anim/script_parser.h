// Reader of scene scripts and live commands (Wey & Zuffo 2000, section 5: "a script language that
// can start and stop actions and change the group order and transparency ... we can read and
// execute scripts in real-time"). One statement per line; `#` comments.
//
//   group NAME alpha A                    declares a group (declaration order = initial order)
//   seed N                                seed of the random curves (an unsigned integer)
//   end T                                 the scene's length, seconds
//   include PATH                          = at 0 include PATH
//   at TIME start ACTION in GROUP [loop] [speed S] [sound PATH]   (PATH relative to this file)
//   at TIME stop ACTION                   interrupt: fade out from the current level
//   at TIME alpha GROUP A [over D]        set (or ramp over D seconds) a group's alpha
//   at TIME order GROUP GROUP ...         reorder the listed groups among their places
//   at TIME speed ACTION S                clock rate of the action's playing instances
//   at TIME include PATH                  the file's commands, shifted by TIME
//
//   TIME := T (seconds from the start) | +T (after the previous `at` of the file) | now (live only)
//
// Live commands are the same statements, one per line; there `+T` counts from now, and a command
// without `at` happens now. docs/animation.md has the details.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "iface/anim/desc.h"
#include "iface/base/diagnostics.h"
#include "iface/base/result.h"

namespace iface::anim {

struct IncludedFile {
  std::string name;  // used in diagnostics and to resolve the file's own includes
  std::string text;
};
// Reads an included file, given the path as written and the name of the including file. The
// parsers do no file I/O themselves: parsers/anim/load.h has a reader for the file system.
using IncludeReader = std::function<Result<IncludedFile>(const std::string& path, const std::string& including_file)>;

// Maximum nesting of includes. Unit: files.
inline constexpr int kMaxIncludeDepth = 16;
// Maximum number of includes read for one script, all files together: 8 files including each
// other ten times would otherwise read 10^7 files. Unit: includes.
inline constexpr std::size_t kMaxIncludes = 10000;
// Maximum number of commands of one script, includes expanded. Unit: commands.
inline constexpr std::size_t kMaxScriptCommands = 1000000;
// Latest time a script or live command may name (`at`, `end`, also after +T and include offsets):
// a scene is played frame by frame, so a time of 1e7 s would ask for hundreds of millions of
// frames. Unit: seconds (86400, a day: the limit of --duration too).
inline constexpr double kMaxSceneSeconds = 86400.0;

// Parses a script. Includes are expanded in place (their commands shifted by the include's time;
// their group declarations merged: a group declared again in another file keeps its first
// declaration, with a warning if the alphas differ; their `seed` and `end` are ignored). Without a
// reader, `include` is an error. Syntax errors are reported as FILE:LINE:COL; the statement is
// dropped and parsing goes on with the next line. Names and values are checked by compileScript.
ScriptDesc parseScript(std::string_view text, const std::string& file_name, DiagnosticSink& sink,
                       const IncludeReader& reader = {});

// Parses one live command line (numbered `line_number` in diagnostics). `now` and `+T` give
// TimeBase::kNow commands; a command without `at` happens now; `seed` and `end` are not allowed.
ScriptDesc parseLiveCommand(std::string_view line, const std::string& source_name, std::uint32_t line_number,
                            DiagnosticSink& sink, const IncludeReader& reader = {});

}  // namespace iface::anim
