// Descriptions: what the parsers produce and the compilers consume (the "offline" half of the
// animator, as in ozz-animation's raw/runtime split). Names are still names here, every value
// keeps the place it was written for diagnostics, and nothing has been validated beyond syntax.
// Programs may also build descriptions directly; compileActions, ExpressionTable::add and
// compileScript validate them all the same.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "iface/anim/curve.h"
#include "iface/anim/envelope.h"
#include "iface/base/diagnostics.h"

namespace iface::anim {

// ---- The action language (paper 4.1) ----------------------------------------------------------

struct CurveDesc {
  CurveKind kind = CurveKind::kConstant;
  SourceLoc loc;  // the curve's name
  std::vector<double> params;
  std::vector<SourceLoc> param_locs;  // one per parameter (may be left empty by programs)
};

// `EXPR Tst Tin Tdur Tout CURVE PARAMS...`
struct EntryDesc {
  std::string expression;  // a BLE name or a named expression of an expression set
  SourceLoc loc;           // the expression name
  Envelope envelope;       // Tst, Tin, Tdur, Tout
  std::array<SourceLoc, 4> time_locs{};
  CurveDesc curve;
};

// `Action NAME Tin Tdur Tout` followed by its entries.
struct ActionDesc {
  std::string name;
  SourceLoc loc;           // the action name
  double fade_in = 0.0;    // Unit: seconds.
  double hold = kForever;  // Unit: seconds; may be kForever.
  double fade_out = 0.0;   // Unit: seconds.
  std::array<SourceLoc, 3> time_locs{};
  std::vector<EntryDesc> entries;
};

// ---- Expression sets (paper 3: "all expressions ... are stored as arrays of weights of BLE") --

// One term `COEFFICIENT * NAME` of a sum.
struct ExpressionTermDesc {
  double coefficient = 1.0;
  std::string name;
  SourceLoc loc;  // the name
};

// `NAME [w1 ... wN]` (is_sum false) or `NAME = a + b - 0.5*c` (is_sum true).
struct NamedExpressionDesc {
  std::string name;
  SourceLoc loc;  // the name
  bool is_sum = false;
  std::vector<double> weights;  // the array, in BLE order
  SourceLoc weights_loc;        // the '['
  std::vector<ExpressionTermDesc> terms;
};

struct ExpressionSetDesc {
  std::vector<NamedExpressionDesc> expressions;
};

// ---- Scene scripts and live commands (paper 5) ------------------------------------------------

enum class CommandKind : std::uint8_t {
  kStart,  // start ACTION in GROUP [loop] [speed S]
  kStop,   // stop ACTION: interrupt, fade out from the current level
  kAlpha,  // alpha GROUP A [over D]
  kOrder,  // order GROUP GROUP ...
  kSpeed,  // speed ACTION S
};

// What a command's time is counted from.
enum class TimeBase : std::uint8_t {
  kStart,  // the start of the scene (time 0 of the runtime)
  kNow,    // live commands: the runtime's time when the command arrives (`now`, `+T`)
};

struct CommandDesc {
  CommandKind kind = CommandKind::kStart;
  TimeBase base = TimeBase::kStart;
  double time = 0.0;   // Unit: seconds after the base.
  SourceLoc loc;       // the command word
  std::string action;  // start, stop, speed
  SourceLoc action_loc;
  std::string group;  // start, alpha
  SourceLoc group_loc;
  double value = 1.0;  // alpha: the target alpha; speed and start: the clock rate (1 = normal)
  SourceLoc value_loc;
  double over = 0.0;  // alpha: the ramp's duration. Unit: seconds.
  SourceLoc over_loc;
  bool loop = false;                // start: restart the action each time it ends
  // start ... sound PATH: a sound that starts with the action (speech with its lip sync). The
  // path as resolved against the directory of the file that wrote it. The animator plays no
  // sound; exporters carry it (docs/lipsync.md).
  std::string sound;
  SourceLoc sound_loc;
  std::vector<std::string> groups;  // order
  std::vector<SourceLoc> group_locs;
};

struct GroupDesc {
  std::string name;
  SourceLoc loc;
  double alpha = 0.0;  // 1 transparent, 0 opaque (paper 4.2)
  SourceLoc alpha_loc;
};

struct ScriptDesc {
  std::vector<GroupDesc> groups;      // in declaration order: the initial group order
  std::vector<CommandDesc> commands;  // in file order (includes expanded in place)
  std::optional<std::uint64_t> seed;  // `seed N`
  std::optional<double> end;          // `end T`: the scene's length. Unit: seconds.
  SourceLoc end_loc;
};

}  // namespace iface::anim
