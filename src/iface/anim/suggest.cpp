#include "iface/anim/suggest.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace iface::anim {

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

namespace {
template <class Range>
std::string suggestFrom(std::string_view name, const Range& candidates) {
  std::string_view best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  std::size_t allowed = std::max<std::size_t>(1, name.size() / 3);
  for (std::string_view c : candidates) {
    // The distance is at least the difference in length: a candidate too far by that alone is
    // skipped without the quadratic comparison (a 10 MB misspelt name costs nothing).
    std::size_t gap = name.size() > c.size() ? name.size() - c.size() : c.size() - name.size();
    if (gap > allowed) continue;
    std::size_t d = editDistance(name, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  if (name.size() < 3 || best.empty() || best_d > allowed || best_d == 0) return "";
  return " (did you mean '" + std::string(best) + "'?)";
}
}  // namespace

std::string didYouMean(std::string_view name, std::span<const std::string_view> candidates) {
  return suggestFrom(name, candidates);
}
std::string didYouMean(std::string_view name, std::span<const std::string> candidates) {
  return suggestFrom(name, candidates);
}

}  // namespace iface::anim
