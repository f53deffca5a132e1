#include "iface/anim/compositor.h"

#include <algorithm>

namespace iface::anim {

void composeLayer(std::span<float> scene, std::span<const float> w, std::span<const float> coverage, double alpha) {
  const auto a = static_cast<float>(alpha);
  const float opacity = 1.0f - a;
  float* s = scene.data();
  const float* wg = w.data();
  const float* cv = coverage.data();
  for (std::size_t e = 0, n = scene.size(); e < n; ++e) {
    float c = std::min(cv[e], 1.0f);
    float alpha_e = 1.0f - opacity * c;
    s[e] = s[e] * alpha_e + wg[e] * opacity;
  }
}

std::uint32_t Compositor::addGroup(std::string name, double alpha) {
  auto g = static_cast<std::uint32_t>(names_.size());
  names_.push_back(std::move(name));
  alpha_.push_back(AlphaRamp{alpha, alpha, 0.0, 0.0});
  order_.push_back(g);
  scratch_.resize(names_.size());
  layers_.resize(2 * names_.size() * n_, 0.0f);
  used_.push_back(0);
  return g;
}

std::optional<std::uint32_t> Compositor::findGroup(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return static_cast<std::uint32_t>(i);
  return std::nullopt;
}

void Compositor::setAlpha(std::uint32_t g, double target, double t, double over) {
  alpha_[g] = AlphaRamp{alpha_[g].at(t), target, t, over};
}

void Compositor::reorder(std::span<const std::uint32_t> groups) {
  // The places the listed groups hold, ascending; then fill them in the listed order.
  std::size_t k = 0;
  for (std::size_t pos = 0; pos < order_.size(); ++pos)
    if (std::find(groups.begin(), groups.end(), order_[pos]) != groups.end())
      scratch_[k++] = static_cast<std::uint32_t>(pos);
  for (std::size_t i = 0; i < k; ++i) order_[scratch_[i]] = groups[i];
}

void Compositor::clearLayers() {
  for (std::size_t g = 0; g < used_.size(); ++g) {
    if (!used_[g]) continue;
    std::fill_n(layers_.begin() + static_cast<std::ptrdiff_t>(2 * g * n_), 2 * n_, 0.0f);
    used_[g] = 0;
  }
}

void Compositor::compose(double t, std::span<float> scene) const {
  std::fill(scene.begin(), scene.end(), 0.0f);
  for (std::uint32_t g : order_) {
    if (!used_[g]) continue;
    double a = alpha_[g].at(t);
    if (a >= 1.0) continue;  // fully transparent
    const float* base = layers_.data() + 2 * std::size_t{g} * n_;
    composeLayer(scene, {base, n_}, {base + n_, n_}, a);
  }
}

}  // namespace iface::anim
