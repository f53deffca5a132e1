// The names an action can drive: the rig's BLE expressions (paper 3, "Basic Library of
// Expressions") and named expressions, each an array of weights over the BLE (paper 3: "All
// expressions created in this module are stored as arrays of weights of BLE"). The animator knows
// expressions only by name and index; it never sees geometry.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "iface/anim/desc.h"
#include "iface/base/diagnostics.h"

namespace iface::anim {

// One nonzero term of an expression: BLE index and coefficient.
struct Term {
  std::uint32_t index = 0;
  float coefficient = 0.0f;
};

class ExpressionTable {
 public:
  ExpressionTable() = default;
  // The BLE names in rig order. Precondition: unique and non-empty names (the rig guarantees it);
  // at most 65535 of them.
  explicit ExpressionTable(std::vector<std::string> ble_names);

  std::size_t bleCount() const { return ble_.size(); }
  const std::vector<std::string>& bleNames() const { return ble_; }
  // The named expressions, in the order they were added.
  const std::vector<std::string>& namedExpressions() const { return named_; }

  // Adds the named expressions of a set. Arrays must have one weight per BLE expression; a sum's
  // terms may name BLE expressions, expressions added before, and expressions of the same set in
  // any order (cycles are errors). A name may not repeat a BLE name or an existing expression.
  // Every problem is reported at its place; the expressions that have one are left out, the others
  // are added. Returns false when it reported an error.
  bool add(const ExpressionSetDesc& set, DiagnosticSink& sink);

  // True for a BLE name or a named expression (case-sensitive).
  bool contains(std::string_view name) const { return index_.find(std::string(name)) != index_.end(); }
  // The BLE index of a BLE name.
  std::optional<std::uint32_t> bleIndex(std::string_view name) const;
  // The dense weights over the BLE of a name (a unit vector for a BLE name), or nullopt.
  std::optional<std::vector<double>> weights(std::string_view name) const;
  // Appends the name's nonzero terms in BLE order; false (nothing appended) when the name is unknown.
  bool appendTerms(std::string_view name, std::vector<Term>& out) const;
  // " (did you mean 'X'?)" against every known name, or "".
  std::string suggest(std::string_view name) const;

 private:
  std::span<const double> namedRow(std::size_t i) const {
    return {named_weights_.data() + i * ble_.size(), ble_.size()};
  }

  std::vector<std::string> ble_;
  std::vector<std::string> named_;
  std::vector<SourceLoc> named_locs_;
  std::vector<double> named_weights_;  // named_.size() rows of bleCount() weights
  // Name -> slot: slots below bleCount() are BLE expressions, the others named expressions.
  std::unordered_map<std::string, std::uint32_t> index_;
};

}  // namespace iface::anim
