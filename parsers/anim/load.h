// Loading the animator's inputs: parse + validate + compile, from text or from files. These are the
// functions the command-line verbs call (`iface weights`, `iface live`, `iface bake`).
//
// Every function reports into the sink (FILE:LINE:COL: error: ...; a file that cannot be read is
// "FILE: error: cannot read ...") and keeps what is valid; the boolean / optional results say
// whether everything was.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "iface/anim/action.h"
#include "iface/anim/expressions.h"
#include "iface/anim/script.h"
#include "iface/base/diagnostics.h"
#include "iface/base/resolver.h"
#include "parsers/anim/script_parser.h"

namespace iface::anim {

// Expression sets into `table` (whose BLE is the rig's). False when an error was reported.
bool loadExpressions(std::string_view text, const std::string& file_name, ExpressionTable& table, DiagnosticSink& sink);
bool loadExpressionFile(const std::string& path, ExpressionTable& table, DiagnosticSink& sink);

// Actions into `library`, names resolved against `table`. False when an error was reported.
bool loadActions(std::string_view text, const std::string& file_name, const ExpressionTable& table,
                 ActionLibrary& library, DiagnosticSink& sink);
bool loadActionFile(const std::string& path, const ExpressionTable& table, ActionLibrary& library,
                    DiagnosticSink& sink);

// An IncludeReader through a resolver: the include's file name is a url (clause 4.5 syntax: a
// relative path is taken relative to the directory of the including file; file: urls work; the
// network is never used), and the resolver's --root and size cap apply. The name given to the
// included file is the resolved path.
IncludeReader resolverIncludeReader(std::shared_ptr<Resolver> resolver);
// The same over a FileResolver with no root.
IncludeReader fileIncludeReader();

// A script, against a library. nullopt when an error was reported. The *File variant reads its
// includes from the file system.
std::optional<Script> loadScript(std::string_view text, const std::string& file_name, const ActionLibrary& library,
                                 DiagnosticSink& sink, const IncludeReader& reader = {});
std::optional<Script> loadScriptFile(const std::string& path, const ActionLibrary& library, DiagnosticSink& sink,
                                     std::shared_ptr<Resolver> resolver = nullptr);

// Everything at once, for the CLI: expression sets (in order; later ones may use earlier ones),
// then actions, then the script (optional: empty path for none).
struct AnimationFiles {
  std::vector<std::string> expression_files;
  std::vector<std::string> action_files;
  std::string script_file;
};
struct Animation {
  ExpressionTable expressions;
  std::shared_ptr<const ActionLibrary> library;  // never null in a returned Animation
  std::optional<Script> script;                  // set when AnimationFiles::script_file was given
};
// `ble_names`: the rig's BLE expression names, in rig order. nullopt when any error was reported
// (all files are still read, so that every error is reported in one run).
// `resolver` reads the files (named by the user) and the script's includes (confined by its root);
// null: a FileResolver with no root.
std::optional<Animation> loadAnimation(std::vector<std::string> ble_names, const AnimationFiles& files,
                                       DiagnosticSink& sink, std::shared_ptr<Resolver> resolver = nullptr);

}  // namespace iface::anim
