// Keyframe reduction: fewer keys, the same curve within a tolerance at every sampled frame.
#include <algorithm>
#include <iterator>
#include <cmath>

#include "iface/bake/reduce.h"

namespace iface {

namespace {
struct Q {
  double x, y, z, w;
};
Q at(const std::vector<float>& q, std::size_t f) { return {q[4 * f], q[4 * f + 1], q[4 * f + 2], q[4 * f + 3]}; }
double dotq(const Q& a, const Q& b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }
// Spherical linear interpolation (what glTF LINEAR means for rotations).
Q slerp(const Q& a, Q b, double u) {
  double d = dotq(a, b);
  if (d < 0) {
    d = -d;
    b = {-b.x, -b.y, -b.z, -b.w};
  }
  double wa, wb;
  if (d > 0.9999995) {
    wa = 1 - u;
    wb = u;
  } else {
    double th = std::acos(std::min(1.0, d));
    wa = std::sin((1 - u) * th) / std::sin(th);
    wb = std::sin(u * th) / std::sin(th);
  }
  Q r{wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z, wa * a.w + wb * b.w};
  double l = std::sqrt(dotq(r, r));
  return {r.x / l, r.y / l, r.z / l, r.w / l};
}
// The angle of the rotation that takes one to the other, 4 atan2(|a - b|, |a + b|) with b on a's
// side: the quaternions are half that angle apart on the unit sphere, and the atan2 form of the
// half of that stays well conditioned for small angles, unlike acos of the dot product, whose
// rounding alone would look like 1e-3 rad between float quaternions.
double angleBetween(const Q& a, Q b) {
  if (dotq(a, b) < 0) b = {-b.x, -b.y, -b.z, -b.w};
  Q d{a.x - b.x, a.y - b.y, a.z - b.z, a.w - b.w}, s{a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w};
  return 4 * std::atan2(std::sqrt(dotq(d, d)), std::sqrt(dotq(s, s)));
}
}  // namespace

// Greedy, from each kept key as far as the interpolation can reach. For the linear components:
// the line from the kept value v_i to a candidate end v_c stays within tolerance t of every sample
// between them exactly when its slope lies inside every sample's interval
// [(v_f - t - v_i)/(f - i), (v_f + t - v_i)/(f - i)] (frames are evenly spaced), so each frame is
// looked at once per component; once an interval is empty no later end can work. For rotations,
// each candidate end is checked against every frame in between (spherical interpolation has no
// such interval form); the first failing end stops the search.
std::vector<std::size_t> reduceJoint(const std::vector<float>& values, std::size_t comps,
                                     const std::vector<double>& tolerances, const std::vector<float>* quats,
                                     double rotation_tolerance, std::size_t frames) {
  std::vector<std::size_t> keep;
  if (frames == 0) return keep;
  keep.push_back(0);
  std::vector<double> lo(comps), hi(comps);
  std::size_t i = 0;
  while (i + 1 < frames) {
    std::fill(lo.begin(), lo.end(), -1e300);
    std::fill(hi.begin(), hi.end(), 1e300);
    std::size_t best = i + 1;
    for (std::size_t c = i + 1; c < frames; ++c) {
      double span = static_cast<double>(c - i);
      bool end_ok = true;
      for (std::size_t k = 0; k < comps && end_ok; ++k) {
        double slope = (static_cast<double>(values[c * comps + k]) - values[i * comps + k]) / span;
        // A little slack for rounding: the check is exact in real numbers.
        end_ok = slope >= lo[k] - 1e-12 && slope <= hi[k] + 1e-12;
      }
      if (quats && c > i + 1) {
        Q a = at(*quats, i), b = at(*quats, c);
        bool rot_ok = true;
        for (std::size_t f = i + 1; f < c && rot_ok; ++f)
          rot_ok = angleBetween(slerp(a, b, static_cast<double>(f - i) / span), at(*quats, f)) <= rotation_tolerance;
        if (!rot_ok) break;
      }
      if (end_ok) best = c;
      bool open = true;
      for (std::size_t k = 0; k < comps; ++k) {
        double v0 = values[i * comps + k], vc = values[c * comps + k];
        lo[k] = std::max(lo[k], (vc - tolerances[k] - v0) / span);
        hi[k] = std::min(hi[k], (vc + tolerances[k] - v0) / span);
        if (lo[k] > hi[k]) open = false;
      }
      if (!open) break;
    }
    keep.push_back(best);
    i = best;
  }
  return keep;
}

std::vector<std::size_t> reduceLinear(const std::vector<float>& values, std::size_t frames, std::size_t comps,
                                      double tolerance) {
  return reduceJoint(values, comps, std::vector<double>(comps, tolerance), nullptr, 0, frames);
}

namespace {
// Keys by halving [a, b] (b is kept; a is already): a segment is kept while `fits(a, b)`, else
// split at its middle frame and each half treated the same way, leftmost first, so keys come out
// in increasing order (consecutive frames always fit).
template <class Fits>
void halveInto(std::size_t a, std::size_t b, const Fits& fits, std::vector<std::size_t>& keep) {
  std::vector<std::pair<std::size_t, std::size_t>> todo = {{a, b}};
  while (!todo.empty()) {
    auto [x, y] = todo.back();
    todo.pop_back();
    if (fits(x, y)) {
      keep.push_back(y);
      continue;
    }
    const std::size_t m = (x + y) / 2;
    todo.push_back({m, y});
    todo.push_back({x, m});
  }
}

// The farthest of the indices j + 1 .. n - 1 that `reaches` (j + 1 is taken to): by doubling,
// then halving between the last index reached and the first not. Every index reached is larger
// than the one before, so the last call that succeeds is the one for the answer.
template <class Reaches>
std::size_t farthest(std::size_t j, std::size_t n, const Reaches& reaches) {
  std::size_t good = j + 1, bad = n;
  for (std::size_t step = 2; j + step < n; step *= 2) {
    if (!reaches(j + step)) {
      bad = j + step;
      break;
    }
    good = j + step;
  }
  if (bad == n && good + 1 < n) {
    if (reaches(n - 1)) good = n - 1;
    else bad = n - 1;
  }
  while (bad - good > 1) {
    const std::size_t mid = (good + bad) / 2;
    if (reaches(mid)) good = mid;
    else bad = mid;
  }
  return good;
}
}  // namespace

std::vector<std::size_t> reduceBisect(const std::vector<float>& values, std::size_t frames, std::size_t comps,
                                      double tolerance) {
  std::vector<std::size_t> keep;
  if (frames == 0) return keep;
  keep.push_back(0);
  if (frames == 1) return keep;
  halveInto(0, frames - 1,
            [&](std::size_t a, std::size_t b) {
              const double span = static_cast<double>(b - a);
              for (std::size_t f = a + 1; f < b; ++f) {
                const double u = static_cast<double>(f - a) / span;
                for (std::size_t k = 0; k < comps; ++k) {
                  const double v0 = values[a * comps + k], v1 = values[b * comps + k];
                  if (std::fabs(v0 + (v1 - v0) * u - values[f * comps + k]) > tolerance) return false;
                }
              }
              return true;
            },
            keep);
  return keep;
}

namespace {
// The places (fractions 0..1 of the segment) at which frame f is within `tol` of the line from
// frame a's values to frame b's in every component: each component allows an interval, and this
// is their intersection [lo, hi] (empty when lo > hi).
void placesOf(const std::vector<float>& v, std::size_t comps, std::size_t a, std::size_t b, std::size_t f, double tol,
              double& lo, double& hi) {
  lo = 0;
  hi = 1;
  for (std::size_t k = 0; k < comps && lo <= hi; ++k) {
    const double d = static_cast<double>(v[b * comps + k]) - v[a * comps + k];
    const double r = static_cast<double>(v[f * comps + k]) - v[a * comps + k];
    if (std::fabs(d) <= 1e-12) {
      if (std::fabs(r) > tol) hi = -1;
      continue;
    }
    double x = (r - tol) / d, y = (r + tol) / d;
    if (x > y) std::swap(x, y);
    lo = std::max(lo, x);
    hi = std::min(hi, y);
  }
}
}  // namespace

// Greedy from each kept frame: the farthest end (searched by doubling, then halving) for which
// every frame between has a place on the line, each place after the one before. Feasibility takes
// the least place for each frame in turn (it leaves the most room to the frames after it). The
// places written are, when they fit, the frames' places in time (the pace is then linear there and
// its ScalarInterpolator needs no key), else the middle of each frame's interval where the order
// allows (other tracks played at this pace then have room on both sides), else the least ones.
Pace reducePaced(const std::vector<float>& values, std::size_t frames, std::size_t comps, double tolerance) {
  Pace p;
  p.place.assign(frames, 0);
  if (frames == 0) return p;
  p.keys.push_back(0);
  // Places increase by at least this much from frame to frame (no two frames at one place,
  // whatever other track is played at this pace). Unit: fraction of the segment.
  constexpr double kStep = 1e-3;
  std::vector<double> s, best_s, lo_of, hi_of, best_lo, best_hi;
  auto fits = [&](std::size_t a, std::size_t b) {
    s.clear();
    lo_of.clear();
    hi_of.clear();
    double from = kStep;
    for (std::size_t f = a + 1; f < b; ++f) {
      double lo, hi;
      placesOf(values, comps, a, b, f, tolerance, lo, hi);
      const double x = std::max(lo, from);
      if (x > std::min(hi, 1 - kStep)) return false;
      s.push_back(x);
      lo_of.push_back(lo);
      hi_of.push_back(hi);
      from = x + kStep;
    }
    return true;
  };
  auto keep = [&]() {
    best_s = s;
    best_lo = lo_of;
    best_hi = hi_of;
  };
  std::size_t i = 0;
  while (i + 1 < frames) {
    best_s.clear();
    best_lo.clear();
    best_hi.clear();
    const std::size_t good = farthest(i, frames, [&](std::size_t b) {
      if (!fits(i, b)) return false;
      keep();
      return true;
    });
    const double span = static_cast<double>(good - i);
    const std::size_t n = good - i - 1;  // frames between
    std::vector<double> at(n);
    // At their places in time, when they fit there.
    bool ok = true;
    for (std::size_t k = 0; k < n && ok; ++k) {
      at[k] = static_cast<double>(k + 1) / span;
      ok = at[k] >= best_lo[k] && at[k] <= best_hi[k];
    }
    if (!ok) {
      // The middles, in order.
      ok = true;
      double from = kStep;
      for (std::size_t k = 0; k < n && ok; ++k) {
        at[k] = std::max(0.5 * (best_lo[k] + best_hi[k]), from);
        ok = at[k] <= std::min(best_hi[k], 1 - kStep);
        from = at[k] + kStep;
      }
    }
    if (!ok) at = best_s;
    for (std::size_t k = 0; k < n; ++k) p.place[i + 1 + k] = static_cast<double>(i) + at[k] * span;
    p.place[good] = static_cast<double>(good);
    p.keys.push_back(good);
    i = good;
  }
  return p;
}

std::vector<std::size_t> reduceOnPace(const std::vector<float>& values, std::size_t frames, std::size_t comps,
                                      double tolerance, const Pace& pace, const std::vector<std::size_t>& required) {
  std::vector<std::size_t> keep;
  if (frames == 0) return keep;
  keep.push_back(0);
  if (frames == 1) return keep;
  auto fits = [&](std::size_t a, std::size_t b) {
    const double span = pace.place[b] - pace.place[a];
    for (std::size_t f = a + 1; f < b; ++f) {
      const double u = span > 0 ? (pace.place[f] - pace.place[a]) / span : 0;
      for (std::size_t k = 0; k < comps; ++k) {
        const double v0 = values[a * comps + k], v1 = values[b * comps + k];
        if (std::fabs(v0 + (v1 - v0) * u - values[f * comps + k]) > tolerance) return false;
      }
    }
    return true;
  };
  // The candidates: the pace keys and the required frames. A segment ends at the next required
  // one at the latest (stop[j]: the first required candidate after j, else the last candidate).
  std::vector<std::size_t> pk;
  if (pace.keys.size() < 2) return keep;
  std::set_union(pace.keys.begin(), pace.keys.end(), required.begin(), required.end(), std::back_inserter(pk));
  std::vector<std::size_t> stop(pk.size(), pk.size() - 1);
  for (std::size_t j = pk.size() - 1, r = required.size(); j-- > 0;) {
    while (r > 0 && required[r - 1] > pk[j + 1]) --r;
    stop[j] = r > 0 && required[r - 1] == pk[j + 1] ? j + 1 : stop[j + 1];
  }
  std::size_t j = 0;
  while (j + 1 < pk.size()) {
    if (fits(pk[j], pk[j + 1])) {
      j = farthest(j, stop[j] + 1, [&](std::size_t k) { return fits(pk[j], pk[k]); });
      keep.push_back(pk[j]);
      continue;
    }
    // Not even to the next candidate: the frames between, halved.
    halveInto(pk[j], pk[j + 1], fits, keep);
    j = j + 1;
  }
  return keep;
}

std::vector<std::size_t> reduceRotations(const std::vector<float>& quats, std::size_t frames, double tolerance) {
  return reduceJoint({}, 0, {}, &quats, tolerance, frames);
}

}  // namespace iface
