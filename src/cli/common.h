// Shared pieces of the verbs: reading VRML input with the common options, printing diagnostics.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cli/args.h"
#include "iface/base/diagnostics.h"
#include "parsers/vrml97/parser.h"

namespace iface::cli {

// The options every verb that reads VRML accepts.
std::vector<OptionSpec> vrmlInputOptions();
// Builds ParseOptions from them; returns false (after a usage message) when a value is bad.
bool parseOptionsFrom(const Args& args, ParseOptions& out);

// Prints diagnostics to stderr (warnings only unless quiet).
void printDiagnostics(const DiagnosticSink& sink, bool quiet_warnings = false);

// Writes text to a file, or to stdout for "" or "-". Returns false after printing an error.
bool writeOutput(const std::string& path, const std::string& text, const std::string& verb);

}  // namespace iface::cli
