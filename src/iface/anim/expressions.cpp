#include "iface/anim/expressions.h"

#include <cmath>

#include "iface/anim/suggest.h"
#include "iface/base/text.h"

namespace iface::anim {

ExpressionTable::ExpressionTable(std::vector<std::string> ble_names) : ble_(std::move(ble_names)) {
  for (std::size_t i = 0; i < ble_.size(); ++i) index_.emplace(ble_[i], static_cast<std::uint32_t>(i));
}

std::optional<std::uint32_t> ExpressionTable::bleIndex(std::string_view name) const {
  auto it = index_.find(std::string(name));
  if (it == index_.end() || it->second >= ble_.size()) return std::nullopt;
  return it->second;
}

std::optional<std::vector<double>> ExpressionTable::weights(std::string_view name) const {
  auto it = index_.find(std::string(name));
  if (it == index_.end()) return std::nullopt;
  std::vector<double> w(ble_.size(), 0.0);
  if (it->second < ble_.size()) {
    w[it->second] = 1.0;
  } else {
    auto row = namedRow(it->second - ble_.size());
    w.assign(row.begin(), row.end());
  }
  return w;
}

bool ExpressionTable::appendTerms(std::string_view name, std::vector<Term>& out) const {
  auto it = index_.find(std::string(name));
  if (it == index_.end()) return false;
  if (it->second < ble_.size()) {
    out.push_back({it->second, 1.0f});
    return true;
  }
  auto row = namedRow(it->second - ble_.size());
  for (std::size_t i = 0; i < row.size(); ++i)
    if (row[i] != 0.0) out.push_back({static_cast<std::uint32_t>(i), static_cast<float>(row[i])});
  return true;
}

std::string ExpressionTable::suggest(std::string_view name) const {
  std::vector<std::string_view> all(ble_.begin(), ble_.end());
  all.insert(all.end(), named_.begin(), named_.end());
  return didYouMean(name, all);
}

namespace {

enum class State : std::uint8_t { kPending, kVisiting, kDone, kFailed };

// Cap on how deeply sums may refer forward to sums of the same set (each level is a frame of the
// depth-first resolution below): a 30,000-long chain would overflow the stack. Unit: levels.
constexpr std::size_t kMaxDefinitionDepth = 1000;

}  // namespace

bool ExpressionTable::add(const ExpressionSetDesc& set, DiagnosticSink& sink) {
  const std::size_t errors_before = sink.errorCount();
  const std::size_t n = ble_.size();
  const auto& exprs = set.expressions;

  // Pass 1: names. The first definition of a name in this set is the one sums refer to.
  std::unordered_map<std::string, std::size_t> local;  // name -> index in exprs
  std::vector<State> state(exprs.size(), State::kPending);
  for (std::size_t i = 0; i < exprs.size(); ++i) {
    const NamedExpressionDesc& e = exprs[i];
    auto existing = index_.find(e.name);
    if (existing != index_.end()) {
      state[i] = State::kFailed;
      if (existing->second < n) {
        sink.error(e.loc, "'" + e.name + "' is a BLE expression of the rig; a named expression cannot redefine it");
      } else {
        sink.error(e.loc, "expression '" + e.name + "' is already defined");
        SourceLoc prev = named_locs_[existing->second - n];
        if (prev.valid()) sink.note(prev, "the previous definition of '" + e.name + "' is here");
      }
      continue;
    }
    auto [it, inserted] = local.emplace(e.name, i);
    if (!inserted) {
      state[i] = State::kFailed;
      sink.error(e.loc, "expression '" + e.name + "' is already defined");
      if (exprs[it->second].loc.valid())
        sink.note(exprs[it->second].loc, "the previous definition of '" + e.name + "' is here");
    }
  }

  // Pass 2: values. Sums are resolved depth first so that they may refer forward.
  std::vector<std::vector<double>> values(exprs.size());
  std::vector<std::string_view> known_names(ble_.begin(), ble_.end());
  known_names.insert(known_names.end(), named_.begin(), named_.end());
  for (const auto& e : exprs) known_names.push_back(e.name);

  auto resolve = [&](auto& self, std::size_t i, std::size_t depth) -> bool {
    if (state[i] == State::kDone) return true;
    if (state[i] == State::kFailed) return false;
    const NamedExpressionDesc& e = exprs[i];
    state[i] = State::kVisiting;
    std::vector<double> w(n, 0.0);
    bool ok = true;
    if (!e.is_sum) {
      if (e.weights.size() != n) {
        sink.error(e.weights_loc.valid() ? e.weights_loc : e.loc,
                   "expression '" + e.name + "' has " + std::to_string(e.weights.size()) + " weight" +
                       (e.weights.size() == 1 ? "" : "s") + "; the rig has " + std::to_string(n) + " BLE expression" +
                       (n == 1 ? "" : "s"));
        ok = false;
      } else {
        for (std::size_t k = 0; k < n; ++k) {
          if (!std::isfinite(e.weights[k])) {
            sink.error(e.weights_loc.valid() ? e.weights_loc : e.loc,
                       "weight " + std::to_string(k + 1) + " of expression '" + e.name + "' must be finite");
            ok = false;
            break;
          }
          w[k] = e.weights[k];
        }
      }
    } else {
      if (e.terms.empty()) {
        sink.error(e.loc, "expression '" + e.name + "' has no terms");
        ok = false;
      }
      for (const ExpressionTermDesc& term : e.terms) {
        if (!std::isfinite(term.coefficient)) {
          sink.error(term.loc, "the coefficient of '" + term.name + "' must be finite");
          ok = false;
          continue;
        }
        auto found = index_.find(term.name);
        if (found != index_.end()) {
          if (found->second < n) {
            w[found->second] += term.coefficient;
          } else {
            auto row = namedRow(found->second - n);
            for (std::size_t k = 0; k < n; ++k) w[k] += term.coefficient * row[k];
          }
          continue;
        }
        auto loc = local.find(term.name);
        if (loc == local.end()) {
          sink.error(term.loc, "unknown expression '" + term.name + "' in the definition of '" + e.name + "'" +
                                   didYouMean(term.name, known_names));
          ok = false;
          continue;
        }
        std::size_t j = loc->second;
        if (state[j] == State::kVisiting) {
          sink.error(term.loc, "expression '" + e.name + "' refers to itself through '" + term.name + "'");
          ok = false;
          continue;
        }
        if (depth >= kMaxDefinitionDepth) {
          sink.error(term.loc, "expression '" + e.name + "' is at the end of a chain of more than " +
                                   std::to_string(kMaxDefinitionDepth) +
                                   " definitions that refer forward (the definition depth limit); define the "
                                   "names before they are used");
          ok = false;
          continue;
        }
        if (!self(self, j, depth + 1)) {
          ok = false;  // already reported where it went wrong
          continue;
        }
        for (std::size_t k = 0; k < n; ++k) w[k] += term.coefficient * values[j][k];
      }
    }
    // Finite terms can still sum past the range of the float weights the runtime uses.
    for (std::size_t k = 0; ok && k < n; ++k)
      if (!(std::fabs(w[k]) <= 3.4e38)) {
        sink.error(e.loc, "expression '" + e.name + "': the weight of '" + ble_[k] +
                              "' is too large for a weight (more than 3.4e38, the float range)");
        ok = false;
      }
    state[i] = ok ? State::kDone : State::kFailed;
    if (ok) values[i] = std::move(w);
    return ok;
  };
  for (std::size_t i = 0; i < exprs.size(); ++i) resolve(resolve, i, 0);

  for (std::size_t i = 0; i < exprs.size(); ++i) {
    if (state[i] != State::kDone) continue;
    index_.emplace(exprs[i].name, static_cast<std::uint32_t>(n + named_.size()));
    named_.push_back(exprs[i].name);
    named_locs_.push_back(exprs[i].loc);
    named_weights_.insert(named_weights_.end(), values[i].begin(), values[i].end());
  }
  return sink.errorCount() == errors_before;
}

}  // namespace iface::anim
