#include "iface/anim/curve.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "iface/anim/noise.h"
#include "iface/anim/random.h"
#include "iface/base/text.h"

namespace iface::anim {

namespace {

constexpr std::array<std::string_view, kCurveKindCount> kNames = {"constant", "linear",  "spline", "sine",
                                                                  "cosine",   "impulse", "noise"};
constexpr std::array<std::string_view, kCurveKindCount> kSignatures = {"value",
                                                                       "(time value) pairs",
                                                                       "(time value) pairs",
                                                                       "amplitude frequency [phase [offset]]",
                                                                       "amplitude frequency [phase [offset]]",
                                                                       "interval jitter width",
                                                                       "frequency amplitude"};

std::string num(double v) {
  return formatDouble(v);
}

std::vector<CurveKey> makeKeys(std::span<const double> tv) {
  std::vector<CurveKey> keys(tv.size() / 2);
  for (std::size_t i = 0; i < keys.size(); ++i) keys[i] = {tv[2 * i], tv[2 * i + 1], 0.0};
  return keys;
}

// Tangents of a Catmull-Rom curve on non-uniform keys: at an inner key the slope of the chord
// through its two neighbours, (v[i+1] - v[i-1]) / (t[i+1] - t[i-1]); at the two end keys 0, so that
// the curve joins the constant hold before the first key and after the last one with a continuous
// derivative (the whole curve, holds included, is C1).
void catmullRomTangents(std::vector<CurveKey>& keys) {
  for (std::size_t i = 1; i + 1 < keys.size(); ++i)
    keys[i].m = (keys[i + 1].v - keys[i - 1].v) / (keys[i + 1].t - keys[i - 1].t);
}

// The segment [keys[i-1], keys[i]] holding t, as i, or 0 before the first key, or size() after the
// last one.
std::size_t segmentAfter(std::span<const CurveKey> keys, double t) {
  auto it = std::upper_bound(keys.begin(), keys.end(), t, [](double x, const CurveKey& k) { return x < k.t; });
  return static_cast<std::size_t>(it - keys.begin());
}

}  // namespace

std::string_view curveName(CurveKind kind) {
  return kNames[static_cast<std::size_t>(kind)];
}

std::optional<CurveKind> curveFromName(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return static_cast<CurveKind>(i);
  return std::nullopt;
}

std::span<const std::string_view> curveNames() {
  return kNames;
}

std::string_view curveSignature(CurveKind kind) {
  return kSignatures[static_cast<std::size_t>(kind)];
}

std::optional<CurveParamError> checkCurveParams(CurveKind kind, std::span<const double> p) {
  const std::string name(curveName(kind));
  const std::size_t n = p.size();
  auto whole = [&](std::string msg) { return CurveParamError{CurveParamError::kWholeCurve, std::move(msg)}; };
  auto at = [&](std::size_t i, std::string msg) { return CurveParamError{i, std::move(msg)}; };
  auto found = [&](const char* what) { return ", found " + std::to_string(n) + " " + what; };

  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i]))
      return at(i, "parameter " + std::to_string(i + 1) + " of curve '" + name + "' must be finite");

  switch (kind) {
    case CurveKind::kConstant:
      if (n != 1)
        return whole("curve 'constant' takes 1 parameter (value)" + found(n == 1 ? "parameter" : "parameters"));
      return std::nullopt;
    case CurveKind::kLinear:
    case CurveKind::kSpline:
      if (n < 2 || n % 2 != 0)
        return whole("curve '" + name + "' takes (time value) pairs" + found(n == 1 ? "number" : "numbers"));
      for (std::size_t i = 2; i < n; i += 2)
        if (!(p[i] > p[i - 2]))
          return at(i, "key time " + num(p[i]) + " of curve '" + name + "' is not after the previous key time " +
                           num(p[i - 2]));
      return std::nullopt;
    case CurveKind::kSine:
    case CurveKind::kCosine:
      if (n < 2 || n > 4)
        return whole("curve '" + name + "' takes 2 to 4 parameters (amplitude frequency [phase [offset]])" +
                     found(n == 1 ? "parameter" : "parameters"));
      return std::nullopt;
    case CurveKind::kImpulse: {
      if (n != 3)
        return whole("curve 'impulse' takes 3 parameters (interval jitter width)" +
                     found(n == 1 ? "parameter" : "parameters"));
      double interval = p[0], jitter = p[1], width = p[2];
      if (!(interval > 0)) return at(0, "impulse interval must be greater than 0, found " + num(interval));
      if (!(jitter >= 0)) return at(1, "impulse jitter must not be negative, found " + num(jitter));
      if (!(width > 0)) return at(2, "impulse width must be greater than 0, found " + num(width));
      if (width > interval)
        return at(2, "impulse width " + num(width) + " is longer than the interval " + num(interval));
      double max_jitter = (interval - width) / 2;
      if (jitter > max_jitter)
        return at(1, "impulse jitter " + num(jitter) + " is larger than (interval - width) / 2 = " + num(max_jitter) +
                         ": pulses could overlap");
      return std::nullopt;
    }
    case CurveKind::kNoise:
      if (n != 2)
        return whole("curve 'noise' takes 2 parameters (frequency amplitude)" +
                     found(n == 1 ? "parameter" : "parameters"));
      if (!(p[0] >= 0)) return at(0, "noise frequency must not be negative, found " + num(p[0]));
      return std::nullopt;
  }
  return whole("unknown curve kind");
}

std::optional<Curve> Curve::make(CurveKind kind, std::span<const double> p) {
  if (checkCurveParams(kind, p)) return std::nullopt;
  auto opt = [&](std::size_t i) { return i < p.size() ? p[i] : 0.0; };
  switch (kind) {
    case CurveKind::kConstant:
      return constant(p[0]);
    case CurveKind::kLinear:
      return linear(p);
    case CurveKind::kSpline:
      return spline(p);
    case CurveKind::kSine:
      return sine(p[0], p[1], opt(2), opt(3));
    case CurveKind::kCosine:
      return cosine(p[0], p[1], opt(2), opt(3));
    case CurveKind::kImpulse:
      return impulse(p[0], p[1], p[2]);
    case CurveKind::kNoise:
      return noise(p[0], p[1]);
  }
  return std::nullopt;
}

Curve Curve::constant(double value) {
  Curve c;
  c.kind_ = CurveKind::kConstant;
  c.p_[0] = value;
  return c;
}

Curve Curve::linear(std::span<const double> tv) {
  Curve c;
  c.kind_ = CurveKind::kLinear;
  c.keys_ = makeKeys(tv);
  return c;
}

Curve Curve::spline(std::span<const double> tv) {
  Curve c;
  c.kind_ = CurveKind::kSpline;
  c.keys_ = makeKeys(tv);
  catmullRomTangents(c.keys_);
  return c;
}

Curve Curve::sine(double amplitude, double frequency_hz, double phase_periods, double offset) {
  Curve c;
  c.kind_ = CurveKind::kSine;
  c.p_[0] = amplitude;
  c.p_[1] = frequency_hz;
  c.p_[2] = phase_periods;
  c.p_[3] = offset;
  return c;
}

Curve Curve::cosine(double amplitude, double frequency_hz, double phase_periods, double offset) {
  Curve c = sine(amplitude, frequency_hz, phase_periods, offset);
  c.kind_ = CurveKind::kCosine;
  return c;
}

Curve Curve::impulse(double interval_s, double jitter_s, double width_s) {
  Curve c;
  c.kind_ = CurveKind::kImpulse;
  c.p_[0] = interval_s;
  c.p_[1] = jitter_s;
  c.p_[2] = width_s;
  return c;
}

Curve Curve::noise(double frequency_hz, double amplitude) {
  Curve c;
  c.kind_ = CurveKind::kNoise;
  c.p_[0] = frequency_hz;
  c.p_[1] = amplitude;
  return c;
}

double Curve::impulseCenter(std::int64_t slot, double interval_s, double jitter_s, std::uint64_t seed) {
  double u = unitFromBits(hashCombine(seed, static_cast<std::uint64_t>(slot)));
  return (static_cast<double>(slot) + 0.5) * interval_s + jitter_s * (2.0 * u - 1.0);
}

double Curve::evaluate(double t, std::uint64_t seed) const {
  // Parameters are finite, but products of huge ones are not (sin of a phase past 1e308 is NaN,
  // amplitude + offset can overflow): a curve's value is held within +-kMaxCurveValue, NaN is 0.
  double v = evaluateRaw(t, seed);
  if (std::isnan(v)) return 0.0;
  return std::clamp(v, -kMaxCurveValue, kMaxCurveValue);
}

double Curve::evaluateRaw(double t, std::uint64_t seed) const {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;  // Unit: radians per period.
  switch (kind_) {
    case CurveKind::kConstant:
      return p_[0];
    case CurveKind::kLinear:
    case CurveKind::kSpline: {
      std::size_t i = segmentAfter(keys_, t);
      if (i == 0) return keys_.front().v;
      if (i == keys_.size()) return keys_.back().v;
      const CurveKey& a = keys_[i - 1];
      const CurveKey& b = keys_[i];
      double dt = b.t - a.t;
      double s = (t - a.t) / dt;
      if (kind_ == CurveKind::kLinear) return a.v + (b.v - a.v) * s;
      // Cubic Hermite basis on [0, 1].
      double s2 = s * s, s3 = s2 * s;
      double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
      return h00 * a.v + h10 * dt * a.m + h01 * b.v + h11 * dt * b.m;
    }
    case CurveKind::kSine:
      return p_[3] + p_[0] * std::sin(kTwoPi * (p_[1] * t + p_[2]));
    case CurveKind::kCosine:
      return p_[3] + p_[0] * std::cos(kTwoPi * (p_[1] * t + p_[2]));
    case CurveKind::kImpulse: {
      double interval = p_[0], width = p_[2];
      double slots = std::floor(t / interval);
      if (!(std::fabs(slots) < 9e18)) return 0.0;  // past the int64 slot numbers: no pulse there
      auto slot = static_cast<std::int64_t>(slots);
      double d = t - impulseCenter(slot, interval, p_[1], seed);
      if (!(std::fabs(d) < width * 0.5)) return 0.0;
      // A raised-cosine (Hann) bump: 1 at the centre, 1/2 a quarter width away, 0 at the edges.
      return 0.5 * (1.0 + std::cos(kTwoPi * d / width));
    }
    case CurveKind::kNoise:
      return p_[1] * perlinNoise1(p_[0] * t + noiseOffset(seed), seed);
  }
  return 0.0;
}

}  // namespace iface::anim
