// The runtime ("director"): plays scripts and live commands on an ActionLibrary and turns time
// into a weight vector over the BLE (Wey & Zuffo 2000, sections 4 and 5). It never sees geometry;
// the rig turns the weights into a face.
//
// Use:
//   auto rt = Runtime(library);            // setup: allocates
//   rt.load(script);                       // setup: groups and timed commands
//   for (each frame) { rt.advanceTo(t); use(rt.weights()); }   // allocates nothing
// Live control: schedule(...) or the immediate start/stop/setAlpha/setOrder/setSpeed (parsers/anim
// has runLiveCommand for the text form). Those may allocate; advance/advanceTo/weights never do.
//
// Semantics (docs/animation.md):
// - An action instance has a clock: seconds since it started, times its speed. Its entries'
//   envelopes and curves, and its own envelope, run on that clock.
// - Starting an action that is already playing interrupts the playing instance (it fades out) and
//   starts a new one: within a group the two cross-fade.
// - Interrupting (stop) starts the fade out from the current level: the level falls linearly from
//   the value L0 it had to 0 over the action's Tout, unless the instance is already in its fade out,
//   which then simply continues (paper 4.1).
// - `loop` restarts the action, clock 0, each time it reaches its length; a stop ends the looping.
// - Commands whose time has passed take effect at once; commands with equal times take effect in
//   the order they were scheduled.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "iface/anim/action.h"
#include "iface/anim/compositor.h"
#include "iface/anim/script.h"

namespace iface::anim {

// The largest weight the runtime outputs (an overflowed weight is held there). Unit: weight.
inline constexpr float kMaxWeight = 3.0e38f;


struct RuntimeOptions {
  // The seed of the random curves. When set, a script's `seed` is ignored; when not, load() takes
  // the script's seed (and 0 is used until then).
  std::optional<std::uint64_t> seed;
  // Room reserved for simultaneous action instances and queued commands (grows as needed, outside
  // advance()). Unit: instances.
  std::size_t reserve_instances = 64;
};

struct StartOptions {
  double speed = 1.0;  // clock rate, >= 0
  bool loop = false;
};

class Runtime {
 public:
  // Precondition: library is not null. The runtime keeps it alive.
  explicit Runtime(std::shared_ptr<const ActionLibrary> library, RuntimeOptions options = {});

  const ActionLibrary& library() const { return *library_; }
  std::uint64_t seed() const { return seed_; }
  // Changes the seed of the random curves (from the next frame on).
  void setSeed(std::uint64_t seed) { seed_ = seed; }

  // ---- Groups -----------------------------------------------------------------------------
  // Declares a group at the end of the order with the given alpha (clamped to [0, 1]); a group of
  // that name that exists already is returned unchanged.
  std::uint32_t declareGroup(std::string_view name, double alpha);
  std::optional<std::uint32_t> findGroup(std::string_view name) const { return compositor_.findGroup(name); }
  std::size_t groupCount() const { return compositor_.groupCount(); }
  const std::string& groupName(std::uint32_t g) const { return compositor_.groupName(g); }
  std::vector<std::string> groupNames() const;
  // A group's alpha at the current time.
  double groupAlpha(std::uint32_t g) const { return compositor_.alpha(g, time_); }
  std::span<const std::uint32_t> groupOrder() const { return compositor_.order(); }

  // ---- Commands ---------------------------------------------------------------------------
  // Loads a compiled script: declares its declared groups (a group that exists keeps its alpha
  // and place), maps its groups by name, and schedules its commands at `offset` + time (TimeBase
  // kStart) or time() + time (kNow). Applies the script's seed unless RuntimeOptions::seed was set.
  // Precondition: the script was compiled against this runtime's library, and its undeclared
  // groups exist here.
  void load(const Script& script, double offset = 0.0);
  // Schedules one command at runtime time `at` (a time already past means now). Its group
  // indices are this runtime's. Precondition: valid indices and values (compileScript's checks).
  void schedule(Command command, double at);
  // Immediate control, at time(); the weights show it after the next advance (advance(0) is fine).
  // Preconditions: valid indices; speed >= 0; alpha in [0, 1]; over >= 0.
  void start(std::uint32_t action, std::uint32_t group, StartOptions options = {});
  void stop(std::uint32_t action);
  void setAlpha(std::uint32_t group, double alpha, double over = 0.0);
  void setOrder(std::span<const std::uint32_t> groups);
  void setSpeed(std::uint32_t action, double speed);

  // ---- Time -------------------------------------------------------------------------------
  // Moves time forward, applies the commands that fall due (each at its own time), drops finished
  // instances and computes the weights at the new time. Never allocates. Precondition: dt >= 0
  // (advanceTo: t >= time()); a time in the past is treated as time().
  void advance(double dt) { advanceTo(time_ + dt); }
  void advanceTo(double t);
  double time() const { return time_; }  // Unit: seconds since the runtime was created.
  // The weights over the BLE (library().bleNames() order) at time(), as of the last advance.
  std::span<const float> weights() const { return scene_; }

  // ---- Inspection -------------------------------------------------------------------------
  std::size_t activeInstances() const { return instances_.size(); }
  std::size_t pendingCommands() const { return events_.size() - next_event_; }
  // The summed envelope level of the action's playing instances at time() (0 if none).
  double actionLevel(std::uint32_t action) const;
  bool isPlaying(std::uint32_t action) const;

 private:
  struct Instance {
    std::uint32_t action = 0;
    std::uint32_t group = 0;
    double anchor_time = 0.0;  // runtime time at which the clock was anchor_clock
    double anchor_clock = 0.0;
    double speed = 1.0;
    bool loop = false;
    bool stopped = false;  // interrupted: level falls from stop_level at stop_clock
    double stop_clock = 0.0;
    double stop_level = 0.0;
  };
  struct Event {
    double time = 0.0;
    Command command;
  };

  double clockAt(const Instance& inst, double t) const;
  double levelAt(const Instance& inst, double clock) const;
  bool finishedAt(const Instance& inst, double clock) const;
  void reanchor(Instance& inst, double t, double clock) const;
  void interrupt(Instance& inst, double t) const;
  void apply(const Command& c, double t);
  void ensureInstanceRoom(std::size_t extra);

  std::shared_ptr<const ActionLibrary> library_;
  RuntimeOptions options_;
  std::uint64_t seed_ = 0;
  double time_ = 0.0;
  Compositor compositor_;
  std::vector<float> scene_;
  std::vector<Instance> instances_;
  std::size_t pending_starts_ = 0;
  std::vector<Event> events_;  // sorted by time; [next_event_, end) are still to come
  std::size_t next_event_ = 0;
};

}  // namespace iface::anim
