// Actions (Wey & Zuffo 2000, section 4.1): scripts of animation that modify the intensity of
// expressions with time. An action is a set of entries, each a curve windowed by an envelope and
// applied to an expression; the action itself is windowed by its own envelope. Weights of the
// entries add up ("the system just add the weights, therefore the order that the expressions are
// specified is not important").
//
// compileActions turns ActionDescs into Actions: names resolved to BLE indices, curves compiled,
// everything validated. Actions are immutable and shared by any number of runtimes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "iface/anim/curve.h"
#include "iface/anim/desc.h"
#include "iface/anim/envelope.h"
#include "iface/anim/expressions.h"
#include "iface/base/diagnostics.h"

namespace iface::anim {

struct ActionEntry {
  Envelope envelope;             // on the action's clock
  Curve curve;                   // on the action's clock
  std::uint32_t term_begin = 0;  // the entry's expression: terms [term_begin, term_begin + term_count)
  std::uint32_t term_count = 0;  // of Action::terms()
};

class Action {
 public:
  const std::string& name() const { return name_; }
  std::uint64_t nameHash() const { return name_hash_; }
  SourceLoc loc() const { return loc_; }
  // The action's own envelope (start 0). Units: seconds.
  const Envelope& envelope() const { return envelope_; }
  // Tin + Tdur + Tout: when the action ends by itself (kForever with an infinite hold). Unit: seconds.
  double length() const { return envelope_.end(); }
  std::span<const ActionEntry> entries() const { return entries_; }
  std::span<const Term> terms() const { return terms_; }
  // The BLE indices some entry drives, ascending, without repeats.
  std::span<const std::uint32_t> driven() const { return driven_; }

  // Adds the action's contribution at `clock` (seconds since it started) with the action-level
  // envelope value `level` (in [0, 1]; interruption may make it differ from envelope().level):
  //   weights[e]  += level * sum over entries i driving e of  env_i(clock) * curve_i(clock) * coef_i[e]
  //   coverage[e] += level * sum over entries i driving e of  env_i(clock)
  // `seed` is the runtime's seed (random curves derive theirs with entrySeed). Never allocates.
  // Precondition: both spans have the library's bleCount() elements.
  void accumulate(double clock, double level, std::uint64_t seed, std::span<float> weights,
                  std::span<float> coverage) const;

  // The weight vector of this action alone at `clock`, level from its own envelope (for tests and
  // tools). Allocates.
  std::vector<float> evaluate(double clock, std::size_t ble_count, std::uint64_t seed = 0) const;

 private:
  friend class ActionLibrary;
  std::string name_;
  std::uint64_t name_hash_ = 0;
  SourceLoc loc_;
  Envelope envelope_;
  std::vector<ActionEntry> entries_;
  std::vector<Term> terms_;
  std::vector<std::uint32_t> driven_;
};

// A set of compiled actions over one BLE.
class ActionLibrary {
 public:
  ActionLibrary() = default;
  // The library drives the BLE of `expressions` (copied: the library does not refer back to it).
  explicit ActionLibrary(const ExpressionTable& expressions) : ble_names_(expressions.bleNames()) {}

  // Validates and compiles actions, resolving expression names against `expressions` (which must
  // have the same BLE as the library). Checks: durations >= 0 and finite (only the holds may be
  // `inf`), curve parameters (checkCurveParams), known expression names (case-sensitive), action
  // names not defined twice (in this call or an earlier one). Each problem is reported at its
  // place; an action with an error is left out, the others are added. Returns false when it
  // reported an error.
  bool add(std::span<const ActionDesc> actions, const ExpressionTable& expressions, DiagnosticSink& sink);

  std::size_t bleCount() const { return ble_names_.size(); }
  const std::vector<std::string>& bleNames() const { return ble_names_; }
  std::size_t size() const { return actions_.size(); }
  const Action& operator[](std::size_t i) const { return actions_[i]; }
  std::optional<std::uint32_t> find(std::string_view name) const;
  // " (did you mean 'X'?)" against the action names, or "".
  std::string suggest(std::string_view name) const;

 private:
  std::vector<std::string> ble_names_;
  std::vector<Action> actions_;
  std::unordered_map<std::string, std::uint32_t> index_;
};

}  // namespace iface::anim
