// Force-included in the WebAssembly build only (-include): Emscripten 3.1.6's libc++ (LLVM 14) has
// std::from_chars / std::to_chars for integers but not for floating point.
// - from_chars(double): parsers/anim/lexer.cpp uses it on the decimal numbers it has already
//   scanned ([-]digits[.digits][e[+-]digits], no leading '+'). For that input strtod (musl:
//   correctly rounded, "C" locale in WebAssembly) gives the same value, and ERANGE maps to
//   result_out_of_range as libstdc++'s from_chars reports it.
// - to_chars(float/double): base/text.cpp formats numbers for messages and text output in their
//   shortest round-trip form. Here: the shortest %.Ng (N = 1..17) that reads back to the same
//   value, so the same digits as libstdc++ (the exponent notation may differ, e.g. 1e+20 vs 1e20).
#pragma once

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

namespace std {

inline from_chars_result from_chars(const char* first, const char* last, double& value) {
  std::string copy(first, last);  // strtod needs a terminator
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(copy.c_str(), &end);
  std::size_t used = static_cast<std::size_t>(end - copy.c_str());
  if (used == 0) return {first, errc::invalid_argument};
  if (errno == ERANGE) return {first + used, errc::result_out_of_range};
  value = v;
  return {first + used, errc{}};
}

namespace iface_wasm_detail {
template <class T>
inline to_chars_result shortest(char* first, char* last, T value) {
  char buf[48];
  int n = 0;
  for (int precision = 1; precision <= 17; ++precision) {
    n = std::snprintf(buf, sizeof buf, "%.*g", precision, static_cast<double>(value));
    if (static_cast<T>(std::strtod(buf, nullptr)) == value) break;
  }
  if (n < 0 || n > last - first) return {last, errc::value_too_large};
  std::memcpy(first, buf, static_cast<std::size_t>(n));
  return {first + n, errc{}};
}
}  // namespace iface_wasm_detail

inline to_chars_result to_chars(char* first, char* last, double value) {
  return iface_wasm_detail::shortest(first, last, value);
}
inline to_chars_result to_chars(char* first, char* last, float value) {
  return iface_wasm_detail::shortest(first, last, value);
}

}  // namespace std
