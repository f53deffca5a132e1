// Reader of expression sets: named expressions as arrays of BLE weights (Wey & Zuffo 2000,
// section 3: "[0.2 -0.3 3.8 4.1 ...]") or as sums of other expressions.
//
//   file := { definition }
//   definition := NAME '[' { NUMBER } ']'          # one weight per BLE expression, in rig order
//               | NAME '=' sum
//   sum  := term { ('+' | '-') term }
//   term := [('+' | '-')] ( [NUMBER '*'] NAME | NAME '*' NUMBER )
//
//   blink = blink_left + blink_right
//   wink  = 0.5*smile_left - blink_right
//
// Line ends mean nothing (a definition ends where the next NAME '[' or NAME '=' begins); commas
// are white space; `#` starts a comment.
#pragma once

#include <string>
#include <string_view>

#include "iface/anim/desc.h"
#include "iface/base/diagnostics.h"

namespace iface::anim {

// Parses an expression set; syntax only (ExpressionTable::add checks the counts and the names;
// loadExpressions in parsers/anim/load.h does both). Definitions with syntax errors are left out.
ExpressionSetDesc parseExpressionSet(std::string_view text, const std::string& file_name, DiagnosticSink& sink);

}  // namespace iface::anim
