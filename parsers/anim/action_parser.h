// Reader of the action language (Wey & Zuffo 2000, section 4.1), exactly as the paper prints it:
//
//   Action Sneeze 0.1 9.6 0.3
//   rotx 0 0 10 0 spline 0 0 3.5 1 4 -2 5 -2 7 0
//   blink 3 0 2.5 2 constant 1
//   Ahhh 0 3 0.5 0.5 constant 1 whistle 3.5 0.5 1 2 constant 1 roty 7 0.2 1 0.2 noise 0.3 1 ...
//
//   file   := { action }
//   action := 'Action' NAME Tin Tdur Tout { entry }
//   entry  := EXPR Tst Tin Tdur Tout CURVE { NUMBER }
//
// Line ends mean nothing: entries may share a line, and a curve's parameters run until the next
// name (which starts the next entry, or is `Action`). Durations are numbers of seconds or `inf`.
// `#` starts a comment. docs/animation.md has the grammar and every curve's parameters.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "iface/anim/desc.h"
#include "iface/base/diagnostics.h"

namespace iface::anim {

// Parses action text; `file_name` is used in diagnostics. Checks the syntax only (what is a
// number, what is a name, where an action starts); values and names are checked by
// ActionLibrary::add (loadActions in parsers/anim/load.h does both). Syntax errors are reported as
// FILE:LINE:COL and the parser goes on with the next entry; the entries with errors are left out.
std::vector<ActionDesc> parseActions(std::string_view text, const std::string& file_name, DiagnosticSink& sink);

}  // namespace iface::anim
