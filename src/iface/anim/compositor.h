// Groups (layers) of actions and their composition (Wey & Zuffo 2000, sections 4.2 and 4.3).
//
// The paper composes, for each group in order,
//     W_scene = W_scene * alpha_group + W_group * (1 - alpha_group)
// (alpha 1: the group is transparent; 0: opaque), and adds that "actions that only make movements
// on the lips are transparent to the rest of the face". This module makes that precise with a
// per-expression coverage (docs/animation.md, "Composition and transparency"):
//
//     c_e     = min(1, sum over the group's entries i driving e of  L_a(i) * env_i)
//     alpha_e = 1 - (1 - alpha_group) * c_e
//     W_scene[e] = W_scene[e] * alpha_e + W_group[e] * (1 - alpha_group)
//
// where L_a is the action's envelope level, env_i the entry's, and W_group already contains both
// factors. With every driving entry fully on (c_e = 1) this is the paper's formula exactly; where a
// group drives nothing (c_e = 0, hence W_group[e] = 0) the scene is left as it was; in between, a
// single action of level L gives W_scene + L (1 - alpha)(v - W_scene): a straight blend, as L goes
// from 0 to 1, between "the action absent" and "the paper's formula with the action fully on".
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace iface::anim {

// One layer of the composition, in place on `scene`. All spans have the same size. `alpha` is the
// group's alpha in [0, 1]. Coverage above 1 is clamped to 1. Never allocates.
void composeLayer(std::span<float> scene, std::span<const float> group_weights, std::span<const float> coverage,
                  double alpha);

// A group's alpha over time: a linear ramp from `from` (at `ramp_start`) to `to` (at
// ramp_start + ramp_duration), then constant.
struct AlphaRamp {
  double from = 0.0;
  double to = 0.0;
  double ramp_start = 0.0;     // Unit: seconds (runtime clock).
  double ramp_duration = 0.0;  // Unit: seconds.
  double at(double t) const {
    if (!(ramp_duration > 0.0) || t >= ramp_start + ramp_duration) return to;
    if (t <= ramp_start) return from;
    return from + (to - from) * ((t - ramp_start) / ramp_duration);
  }
};

// The groups, their alphas and their order, and one weight and one coverage layer per group.
class Compositor {
 public:
  explicit Compositor(std::size_t ble_count = 0) : n_(ble_count) {}

  std::size_t bleCount() const { return n_; }
  std::size_t groupCount() const { return names_.size(); }

  // Declares a group at the end of the order and returns its index. Allocates. Precondition:
  // alpha in [0, 1] and the name not yet declared (findGroup).
  std::uint32_t addGroup(std::string name, double alpha);
  std::optional<std::uint32_t> findGroup(std::string_view name) const;
  const std::string& groupName(std::uint32_t g) const { return names_[g]; }

  // The alpha of group g at time t (seconds).
  double alpha(std::uint32_t g, double t) const { return alpha_[g].at(t); }
  // From time t, ramps group g's alpha from its value at t to `target` over `over` seconds
  // (0: at once). Precondition: target in [0, 1], over >= 0.
  void setAlpha(std::uint32_t g, double target, double t, double over);

  // The composition order (first composed first; later groups affect the scene more).
  std::span<const std::uint32_t> order() const { return order_; }
  // Reorders some groups among themselves: the listed groups take, in the listed order, the
  // places in the order that they held between them; the other groups keep their places. Listing
  // every group sets the whole order. Precondition: valid, distinct indices. Never allocates.
  void reorder(std::span<const std::uint32_t> groups);

  // Per frame: clear the layers, accumulate into them, compose. None of these allocates.
  void clearLayers();
  std::span<float> layerWeights(std::uint32_t g) {
    used_[g] = 1;
    return {layers_.data() + (2 * std::size_t{g}) * n_, n_};
  }
  std::span<float> layerCoverage(std::uint32_t g) {
    used_[g] = 1;
    return {layers_.data() + (2 * std::size_t{g} + 1) * n_, n_};
  }
  // Zeroes `scene` (the canonical face) and composes every group in order at time t. Groups whose
  // layers were not touched since clearLayers() are skipped, as the paper says ("If no action is
  // performed in a group, it skips to the next"). Precondition: scene.size() == bleCount().
  void compose(double t, std::span<float> scene) const;

 private:
  std::size_t n_ = 0;
  std::vector<std::string> names_;
  std::vector<AlphaRamp> alpha_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> scratch_;  // reorder() positions, sized with the groups
  std::vector<float> layers_;           // per group: n_ weights then n_ coverages
  std::vector<std::uint8_t> used_;
};

}  // namespace iface::anim
