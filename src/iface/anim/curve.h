// Curves: the functions of time that drive an expression's weight inside an action (Wey & Zuffo
// 2000, section 4.1: "constant, linear interpolation, B-splines, sine, cosine, non-predictable
// impulse and Perlin Noise"). A curve is evaluated on its action's clock (seconds since the action
// started, times its speed), not on a clock of its own; the entry's envelope windows it.
//
// The kinds and their parameters (docs/animation.md has the full table):
//   constant V                       V
//   linear   T1 V1 T2 V2 ...         straight lines between the (time, value) keys
//   spline   T1 V1 T2 V2 ...         a C1 cubic Hermite (Catmull-Rom) curve through the keys
//   sine     A F [P [O]]             O + A sin(2 pi (F t + P)); F in Hz, P in periods
//   cosine   A F [P [O]]             O + A cos(2 pi (F t + P))
//   impulse  I J W                   one pulse of width W per interval I, jittered by up to +-J
//   noise    F A                     A * gradient noise at F t + o (F in Hz, o a seeded shift)
// Before the first key and after the last one, linear and spline hold the end values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace iface::anim {

enum class CurveKind : std::uint8_t { kConstant, kLinear, kSpline, kSine, kCosine, kImpulse, kNoise };
inline constexpr std::size_t kCurveKindCount = 7;  // Unit: curve kinds.

// The action-language name of a kind ("constant", "spline", ...).
std::string_view curveName(CurveKind kind);
// The kind of a name (case-sensitive), or nullopt.
std::optional<CurveKind> curveFromName(std::string_view name);
// All names, in CurveKind order (for "did you mean" suggestions and documentation).
std::span<const std::string_view> curveNames();
// The parameter list of a kind as written in messages: "value", "(time value) pairs", ...
std::string_view curveSignature(CurveKind kind);

// A problem with a curve's parameters: the index of the parameter at fault, or kWholeCurve when
// the count is wrong.
struct CurveParamError {
  static constexpr std::size_t kWholeCurve = static_cast<std::size_t>(-1);  // not a parameter index
  std::size_t param = kWholeCurve;
  std::string message;
};
// Checks the number and values of a curve's parameters; nullopt when they are valid.
std::optional<CurveParamError> checkCurveParams(CurveKind kind, std::span<const double> params);

// One key of a linear or spline curve: time (seconds), value, and the tangent dv/dt used by the
// spline (per second).
struct CurveKey {
  double t = 0.0;
  double v = 0.0;
  double m = 0.0;
};

// The largest magnitude a curve's value takes (larger values and overflows are held there; NaN
// is 0), so that a weight stays finite through the sums and products after it. Unit: weight.
inline constexpr double kMaxCurveValue = 1e6;

// A compiled curve: immutable, cheap to evaluate, never allocates after construction.
class Curve {
 public:
  Curve() = default;  // constant 0

  // A curve of any kind from its parameters as written in the action language. Returns nullopt
  // when checkCurveParams rejects them.
  static std::optional<Curve> make(CurveKind kind, std::span<const double> params);

  // Direct constructors; preconditions as checkCurveParams states (keys: an even count of at least
  // two numbers with strictly increasing times; impulse: interval > 0, 0 < width <= interval,
  // 0 <= jitter <= (interval - width) / 2).
  static Curve constant(double value);
  static Curve linear(std::span<const double> time_value_pairs);
  static Curve spline(std::span<const double> time_value_pairs);
  static Curve sine(double amplitude, double frequency_hz, double phase_periods = 0.0, double offset = 0.0);
  static Curve cosine(double amplitude, double frequency_hz, double phase_periods = 0.0, double offset = 0.0);
  static Curve impulse(double interval_s, double jitter_s, double width_s);
  static Curve noise(double frequency_hz, double amplitude);

  // The value at time t (seconds of the action's clock). `seed` only matters to impulse and noise,
  // which are pure functions of (t, seed).
  double evaluate(double t, std::uint64_t seed = 0) const;

  CurveKind kind() const { return kind_; }
  // True for the kinds whose value depends on the seed (impulse, noise).
  bool usesSeed() const { return kind_ == CurveKind::kImpulse || kind_ == CurveKind::kNoise; }
  // linear and spline: the keys with their tangents (empty for the other kinds).
  std::span<const CurveKey> keys() const { return keys_; }

  // The centre of the impulse pulse in slot k (the interval [k I, (k+1) I)):
  //   (k + 1/2) I + J (2 u - 1),  u = a uniform number in [0, 1) hashed from (seed, k).
  // With J <= (I - W) / 2 the whole pulse stays inside its slot. Unit: seconds.
  static double impulseCenter(std::int64_t slot, double interval_s, double jitter_s, std::uint64_t seed);

 private:
  double evaluateRaw(double t, std::uint64_t seed) const;
  CurveKind kind_ = CurveKind::kConstant;
  double p_[4] = {0.0, 0.0, 0.0, 0.0};  // kind-specific scalars, in the action-language order
  std::vector<CurveKey> keys_;
};

}  // namespace iface::anim
