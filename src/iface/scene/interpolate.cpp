#include "iface/scene/interpolate.h"

#include <algorithm>
#include <cmath>

namespace iface {

namespace {
// The segment of `key` containing f: (i, u) with key[i] <= f <= key[i+1], u the fraction between.
std::pair<std::size_t, float> segment(const std::vector<float>& key, float f) {
  if (key.empty()) return {0, 0};
  if (f <= key.front()) return {0, 0};
  if (f >= key.back()) return {key.size() - 1, 0};
  std::size_t i = static_cast<std::size_t>(std::upper_bound(key.begin(), key.end(), f) - key.begin()) - 1;
  float span = key[i + 1] - key[i];
  return {i, span > 0 ? (f - key[i]) / span : 0};
}
}  // namespace

std::vector<float> interpolateLinear(const std::vector<float>& key, const std::vector<float>& kv, std::size_t comps,
                                     float f) {
  std::vector<float> out(comps, 0.0f);
  if (key.empty() || kv.size() < key.size() * comps) return out;
  auto [i, u] = segment(key, f);
  for (std::size_t c = 0; c < comps; ++c) {
    float a = kv[i * comps + c];
    float b = i + 1 < key.size() ? kv[(i + 1) * comps + c] : a;
    out[c] = a + (b - a) * u;
  }
  return out;
}

std::array<float, 4> interpolateOrientation(const std::vector<float>& key, const std::vector<float>& kv, float f) {
  if (key.empty() || kv.size() < key.size() * 4) return {0, 0, 1, 0};
  auto [i, u] = segment(key, f);
  Quat a = Quat::fromAxisAngle(kv[4 * i], kv[4 * i + 1], kv[4 * i + 2], kv[4 * i + 3]);
  Quat b = i + 1 < key.size() ? Quat::fromAxisAngle(kv[4 * i + 4], kv[4 * i + 5], kv[4 * i + 6], kv[4 * i + 7]) : a;
  double d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (d < 0) {  // the shortest arc (clause 6.32)
    b = {-b.w, -b.x, -b.y, -b.z};
    d = -d;
  }
  double wa = 1 - u, wb = u;
  if (d < 0.9999995) {
    double th = std::acos(d);
    wa = std::sin((1 - u) * th) / std::sin(th);
    wb = std::sin(u * th) / std::sin(th);
  }
  Quat q = Quat{wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z}.normalized();
  double ax, ay, az, angle;
  q.toAxisAngle(ax, ay, az, angle);
  return {static_cast<float>(ax), static_cast<float>(ay), static_cast<float>(az), static_cast<float>(angle)};
}

float timeSensorFraction(double t, double start, double cycle, bool loop) {
  if (cycle <= 0 || t < start) return 0;
  double e = (t - start) / cycle;
  if (!loop && e >= 1) return 1;
  double frac = e - std::floor(e);
  // At the end of each cycle fraction_changed is 1, not 0 (clause 6.50: "if f == 0.0 and now >
  // startTime, fraction_changed = 1.0").
  if (frac == 0 && e > 0) return 1.0f;
  return static_cast<float>(frac);
}

}  // namespace iface
