// Shared pieces of the verbs: reading VRML input with the common options, printing diagnostics.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "cli/args.h"
#include "iface/base/diagnostics.h"
#include "parsers/vrml97/parser.h"

namespace iface::cli {

// The options every verb that reads VRML accepts.
std::vector<OptionSpec> vrmlInputOptions();
// Builds ParseOptions from them; returns false (after a usage message) when a value is bad.
bool parseOptionsFrom(const Args& args, ParseOptions& out);

// --strict, for the verbs that read leniently by default (convert, render, extract): refuse a file
// with extension nodes or fields as `check` does. --lenient, for fmt: skip them instead.
OptionSpec strictOption();
OptionSpec lenientOption();
// ParseOptions::lenient from --strict / --lenient: lenient unless --strict when
// `lenient_by_default`, else only with --lenient.
void lenientFrom(const Args& args, bool lenient_by_default, ParseOptions& out);
// "skipped: 2 nodes (KbdSensor x2), 1 field, 1 ROUTE" for a lenient read's Scene::dropped; "" when
// nothing was skipped.
std::string droppedSummary(const std::vector<DroppedItem>& dropped);

// Prints diagnostics to stderr (warnings only unless quiet).
void printDiagnostics(const DiagnosticSink& sink, bool quiet_warnings = false);

// Writes text to a file, or to stdout for "" or "-". Returns false after printing an error.
bool writeOutput(const std::string& path, const std::string& text, const std::string& verb);
// The same for an output made in pieces (a .glb's chunks), written one after the other.
bool writeOutput(const std::string& path, const std::vector<std::string_view>& pieces, const std::string& verb);

// Progress on a terminal: "\riface VERB: WHAT i/n" on stderr, only when stderr is a terminal.
class Progress {
 public:
  Progress(std::string verb, std::string what, std::size_t total);
  ~Progress();
  void step(std::size_t done, const std::string& detail = "");

 private:
  std::string verb_, what_;
  std::size_t total_;
  bool tty_;
  bool shown_ = false;
};

}  // namespace iface::cli
namespace iface {
class FaceRig;
}
namespace iface::cli {
// Weights from --weights "w1 w2 ..." or --set NAME=W (repeatable) for a rig; false after a usage
// message (defined in cmd_pose.cpp).
bool weightsFromArgs(const Args& args, const FaceRig& rig, std::vector<float>& w);

// Reads and parses a VRML file with the common options, printing its diagnostics. Returns nullptr
// (after printing) when it has errors.
std::unique_ptr<Scene> loadScene(const std::string& path, const ParseOptions& po);

}  // namespace iface::cli
