#include "iface/anim/runtime.h"

#include <algorithm>
#include <cmath>

namespace iface::anim {

Runtime::Runtime(std::shared_ptr<const ActionLibrary> library, RuntimeOptions options)
    : library_(std::move(library)),
      options_(options),
      seed_(options.seed.value_or(0)),
      compositor_(library_->bleCount()),
      scene_(library_->bleCount(), 0.0f) {
  instances_.reserve(options.reserve_instances);
  events_.reserve(options.reserve_instances);
}

std::uint32_t Runtime::declareGroup(std::string_view name, double alpha) {
  if (auto g = compositor_.findGroup(name)) return *g;
  return compositor_.addGroup(std::string(name), std::clamp(alpha, 0.0, 1.0));
}

std::vector<std::string> Runtime::groupNames() const {
  std::vector<std::string> names;
  for (std::uint32_t g = 0; g < compositor_.groupCount(); ++g) names.push_back(compositor_.groupName(g));
  return names;
}

void Runtime::ensureInstanceRoom(std::size_t extra) {
  std::size_t need = instances_.size() + pending_starts_ + extra;
  if (need > instances_.capacity()) instances_.reserve(std::max(need, 2 * instances_.capacity()));
}

void Runtime::load(const Script& script, double offset) {
  std::vector<std::uint32_t> map(script.groups.size());
  for (std::size_t i = 0; i < script.groups.size(); ++i) {
    const ScriptGroup& g = script.groups[i];
    map[i] = g.declared ? declareGroup(g.name, g.alpha) : compositor_.findGroup(g.name).value_or(0);
  }
  if (script.seed && !options_.seed) seed_ = *script.seed;
  for (const Command& c : script.commands) {
    Command m = c;
    m.group = m.kind == CommandKind::kStart || m.kind == CommandKind::kAlpha ? map[c.group] : 0;
    for (std::uint32_t& g : m.groups) g = map[g];
    double at = (c.base == TimeBase::kNow ? time_ : offset) + c.time;
    schedule(std::move(m), at);
  }
}

void Runtime::schedule(Command command, double at) {
  if (command.kind == CommandKind::kStart) {
    ensureInstanceRoom(1);
    ++pending_starts_;
  }
  // Drop the commands already played once they are the bulk of the queue (keeps a long live
  // session's queue short).
  if (next_event_ > 32 && next_event_ * 2 > events_.size()) {
    events_.erase(events_.begin(), events_.begin() + static_cast<std::ptrdiff_t>(next_event_));
    next_event_ = 0;
  }
  at = std::max(at, time_);
  auto pos = std::upper_bound(events_.begin() + static_cast<std::ptrdiff_t>(next_event_), events_.end(), at,
                              [](double t, const Event& e) { return t < e.time; });
  events_.insert(pos, Event{at, std::move(command)});
}

void Runtime::start(std::uint32_t action, std::uint32_t group, StartOptions options) {
  Command c;
  c.kind = CommandKind::kStart;
  c.action = action;
  c.group = group;
  c.value = options.speed;
  c.loop = options.loop;
  ensureInstanceRoom(1);
  ++pending_starts_;
  apply(c, time_);
}

void Runtime::stop(std::uint32_t action) {
  Command c;
  c.kind = CommandKind::kStop;
  c.action = action;
  apply(c, time_);
}

void Runtime::setAlpha(std::uint32_t group, double alpha, double over) {
  compositor_.setAlpha(group, alpha, time_, over);
}

void Runtime::setOrder(std::span<const std::uint32_t> groups) {
  compositor_.reorder(groups);
}

void Runtime::setSpeed(std::uint32_t action, double speed) {
  Command c;
  c.kind = CommandKind::kSpeed;
  c.action = action;
  c.value = speed;
  apply(c, time_);
}

double Runtime::clockAt(const Instance& inst, double t) const {
  double clock = inst.anchor_clock + (t - inst.anchor_time) * inst.speed;
  if (inst.loop && !inst.stopped) {
    double len = (*library_)[inst.action].length();
    if (std::isfinite(len) && len > 0.0) clock -= len * std::floor(clock / len);
  }
  return clock;
}

double Runtime::levelAt(const Instance& inst, double clock) const {
  const Envelope& env = (*library_)[inst.action].envelope();
  if (!inst.stopped) return env.level(clock);
  double u = clock - inst.stop_clock;
  if (!(u < env.fade_out)) return 0.0;
  return inst.stop_level * (1.0 - u / env.fade_out);
}

bool Runtime::finishedAt(const Instance& inst, double clock) const {
  const Envelope& env = (*library_)[inst.action].envelope();
  if (inst.stopped) return !(clock - inst.stop_clock < env.fade_out) || inst.stop_level <= 0.0;
  return !inst.loop && clock >= env.end();
}

void Runtime::reanchor(Instance& inst, double t, double clock) const {
  inst.anchor_time = t;
  inst.anchor_clock = clock;
}

void Runtime::interrupt(Instance& inst, double t) const {
  if (inst.stopped) return;
  double clock = clockAt(inst, t);  // wrapped when looping
  reanchor(inst, t, clock);
  inst.loop = false;
  const Envelope& env = (*library_)[inst.action].envelope();
  if (clock >= env.fadeOutStart()) return;  // already fading out: the fade continues as it was
  inst.stopped = true;
  inst.stop_clock = clock;
  inst.stop_level = env.level(clock);
}

void Runtime::apply(const Command& c, double t) {
  switch (c.kind) {
    case CommandKind::kStart: {
      for (Instance& inst : instances_)
        if (inst.action == c.action) interrupt(inst, t);
      Instance inst;
      inst.action = c.action;
      inst.group = c.group;
      inst.anchor_time = t;
      inst.anchor_clock = 0.0;
      inst.speed = c.value;
      inst.loop = c.loop;
      // Capacity was reserved when the start was scheduled: this push_back does not allocate.
      instances_.push_back(inst);
      if (pending_starts_ > 0) --pending_starts_;
      break;
    }
    case CommandKind::kStop:
      for (Instance& inst : instances_)
        if (inst.action == c.action) interrupt(inst, t);
      break;
    case CommandKind::kSpeed:
      for (Instance& inst : instances_) {
        if (inst.action != c.action) continue;
        reanchor(inst, t, clockAt(inst, t));
        inst.speed = c.value;
      }
      break;
    case CommandKind::kAlpha:
      compositor_.setAlpha(c.group, c.value, t, c.over);
      break;
    case CommandKind::kOrder:
      compositor_.reorder(c.groups);
      break;
  }
}

void Runtime::advanceTo(double t) {
  if (!(t >= time_)) t = time_;
  while (next_event_ < events_.size() && events_[next_event_].time <= t) {
    const Event& e = events_[next_event_++];
    apply(e.command, std::max(e.time, time_));
  }
  time_ = t;

  // Drop finished instances (stable: the summation order, hence the output bits, stay put).
  instances_.erase(std::remove_if(instances_.begin(), instances_.end(),
                                  [&](const Instance& inst) { return finishedAt(inst, clockAt(inst, t)); }),
                   instances_.end());

  compositor_.clearLayers();
  for (const Instance& inst : instances_) {
    double clock = clockAt(inst, t);
    double level = levelAt(inst, clock);
    if (!(level > 0.0)) continue;
    (*library_)[inst.action].accumulate(clock, level, seed_, compositor_.layerWeights(inst.group),
                                        compositor_.layerCoverage(inst.group));
  }
  compositor_.compose(t, scene_);
  // Non-finite numbers never leave the animator: a weight that overflowed (huge curve values
  // times huge coefficients) is held at the float range, and NaN becomes 0.
  for (float& w : scene_)
    if (!std::isfinite(w)) w = std::isnan(w) ? 0.0f : std::copysign(kMaxWeight, w);
}

double Runtime::actionLevel(std::uint32_t action) const {
  double sum = 0.0;
  for (const Instance& inst : instances_)
    if (inst.action == action) sum += levelAt(inst, clockAt(inst, time_));
  return sum;
}

bool Runtime::isPlaying(std::uint32_t action) const {
  return std::any_of(instances_.begin(), instances_.end(), [&](const Instance& i) { return i.action == action; });
}

}  // namespace iface::anim
