#include "iface/anim/action.h"

#include <algorithm>
#include <cmath>

#include "iface/anim/random.h"
#include "iface/anim/suggest.h"
#include "iface/base/text.h"

namespace iface::anim {

void Action::accumulate(double clock, double level, std::uint64_t seed, std::span<float> weights,
                        std::span<float> coverage) const {
  const Term* terms = terms_.data();
  for (std::uint32_t i = 0; i < entries_.size(); ++i) {
    const ActionEntry& entry = entries_[i];
    double k = entry.envelope.level(clock);
    if (k <= 0.0) continue;  // an entry outside its envelope neither weighs nor covers
    double kc = k * level;
    std::uint64_t s = entry.curve.usesSeed() ? entrySeed(seed, name_hash_, i) : 0;
    auto v = static_cast<float>(entry.curve.evaluate(clock, s) * kc);
    auto c = static_cast<float>(kc);
    for (const Term *t = terms + entry.term_begin, *end = t + entry.term_count; t != end; ++t) {
      weights[t->index] += v * t->coefficient;
      coverage[t->index] += c;
    }
  }
}

std::vector<float> Action::evaluate(double clock, std::size_t ble_count, std::uint64_t seed) const {
  std::vector<float> w(ble_count, 0.0f), c(ble_count, 0.0f);
  double level = envelope_.level(clock);
  if (level > 0.0) accumulate(clock, level, seed, w, c);
  return w;
}

std::optional<std::uint32_t> ActionLibrary::find(std::string_view name) const {
  auto it = index_.find(std::string(name));
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::string ActionLibrary::suggest(std::string_view name) const {
  std::vector<std::string_view> names;
  names.reserve(actions_.size());
  for (const Action& a : actions_) names.push_back(a.name());
  return didYouMean(name, names);
}

namespace {

// Checks one duration; `what` names it in messages ("Tin of action 'Sneeze'").
bool checkDuration(double v, bool may_be_infinite, SourceLoc loc, const std::string& what, DiagnosticSink& sink) {
  if (std::isnan(v)) {
    sink.error(loc, what + " is not a number");
    return false;
  }
  if (v < 0) {
    sink.error(loc, "negative duration " + formatDouble(v) + " for " + what);
    return false;
  }
  if (std::isinf(v) && !may_be_infinite) {
    sink.error(loc, what + " must be finite (only Tdur may be 'inf')");
    return false;
  }
  return true;
}

SourceLoc locOr(std::span<const SourceLoc> locs, std::size_t i, SourceLoc fallback) {
  return i < locs.size() && locs[i].valid() ? locs[i] : fallback;
}

}  // namespace

bool ActionLibrary::add(std::span<const ActionDesc> actions, const ExpressionTable& expressions, DiagnosticSink& sink) {
  const std::size_t errors_before = sink.errorCount();
  if (ble_names_.empty()) ble_names_ = expressions.bleNames();
  if (expressions.bleNames() != ble_names_) {
    sink.error(SourceLoc{}, "the expression table's BLE differs from the action library's");
    return false;
  }
  std::unordered_map<std::string, SourceLoc> defined_here;

  for (const ActionDesc& d : actions) {
    bool ok = true;
    if (d.name.empty()) {
      sink.error(d.loc, "an action needs a name");
      ok = false;
    }
    if (auto it = index_.find(d.name); it != index_.end()) {
      sink.error(d.loc, "action '" + d.name + "' is already defined");
      if (actions_[it->second].loc().valid())
        sink.note(actions_[it->second].loc(), "the previous definition of '" + d.name + "' is here");
      ok = false;
    } else if (auto [prev, inserted] = defined_here.emplace(d.name, d.loc); !inserted) {
      sink.error(d.loc, "action '" + d.name + "' is already defined");
      if (prev->second.valid()) sink.note(prev->second, "the previous definition of '" + d.name + "' is here");
      ok = false;
    }
    const std::string of_action = " of action '" + d.name + "'";
    ok &= checkDuration(d.fade_in, false, locOr(d.time_locs, 0, d.loc), "Tin" + of_action, sink);
    ok &= checkDuration(d.hold, true, locOr(d.time_locs, 1, d.loc), "Tdur" + of_action, sink);
    ok &= checkDuration(d.fade_out, false, locOr(d.time_locs, 2, d.loc), "Tout" + of_action, sink);

    Action a;
    a.name_ = d.name;
    a.name_hash_ = hashName(d.name);
    a.loc_ = d.loc;
    a.envelope_ = Envelope{0.0, d.fade_in, d.hold, d.fade_out};
    for (const EntryDesc& e : d.entries) {
      bool entry_ok = true;
      const std::string of_entry = " of entry '" + e.expression + "'";
      static constexpr const char* kTimeNames[4] = {"Tst", "Tin", "Tdur", "Tout"};
      const double times[4] = {e.envelope.start, e.envelope.fade_in, e.envelope.hold, e.envelope.fade_out};
      for (int k = 0; k < 4; ++k)
        entry_ok &= checkDuration(times[k], k == 2, locOr(e.time_locs, static_cast<std::size_t>(k), e.loc),
                                  std::string(kTimeNames[k]) + of_entry, sink);
      if (auto err = checkCurveParams(e.curve.kind, e.curve.params)) {
        SourceLoc where = err->param == CurveParamError::kWholeCurve
                              ? e.curve.loc
                              : locOr(e.curve.param_locs, err->param, e.curve.loc);
        sink.error(where.valid() ? where : e.loc, err->message);
        entry_ok = false;
      }
      ActionEntry entry;
      entry.term_begin = static_cast<std::uint32_t>(a.terms_.size());
      if (!expressions.appendTerms(e.expression, a.terms_)) {
        sink.error(e.loc, "unknown expression '" + e.expression +
                              "': not a BLE expression of the rig nor a named "
                              "expression" +
                              expressions.suggest(e.expression));
        entry_ok = false;
      }
      entry.term_count = static_cast<std::uint32_t>(a.terms_.size() - entry.term_begin);
      if (!entry_ok) {
        a.terms_.resize(entry.term_begin);
        ok = false;
        continue;
      }
      entry.envelope = e.envelope;
      entry.curve = *Curve::make(e.curve.kind, e.curve.params);
      a.entries_.push_back(std::move(entry));
    }
    if (!ok) continue;
    if (d.entries.empty()) sink.warning(d.loc, "action '" + d.name + "' has no entries");
    for (const Term& t : a.terms_) a.driven_.push_back(t.index);
    std::sort(a.driven_.begin(), a.driven_.end());
    a.driven_.erase(std::unique(a.driven_.begin(), a.driven_.end()), a.driven_.end());
    index_.emplace(a.name_, static_cast<std::uint32_t>(actions_.size()));
    actions_.push_back(std::move(a));
  }
  return sink.errorCount() == errors_before;
}

}  // namespace iface::anim
