// Deterministic hashing for the random curves (impulse and noise). Everything the animator calls
// "random" is a pure function of a 64-bit seed, so a scene renders to the same weights on every
// run and every platform (no std::hash, no std::random distributions, whose output is
// implementation-defined).
#pragma once

#include <cstdint>
#include <string_view>

namespace iface::anim {

// The SplitMix64 finaliser (Steele, Lea & Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014): a bijective 64-bit mix with good avalanche.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Combines a seed with a value (order matters).
constexpr std::uint64_t hashCombine(std::uint64_t seed, std::uint64_t value) {
  return mix64(seed ^ mix64(value));
}

// FNV-1a, 64-bit, of a name: stable across runs and platforms.
constexpr std::uint64_t hashName(std::string_view s) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ull;
  }
  return h;
}

// The top 53 bits of a hash as a double in [0, 1).
constexpr double unitFromBits(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * (1.0 / 9007199254740992.0);  // 2^-53
}

// The seed of one random curve: the runtime's seed, the action (by name, so that adding an action
// to a library does not change the others) and the entry's index inside the action.
constexpr std::uint64_t entrySeed(std::uint64_t runtime_seed, std::uint64_t action_name_hash,
                                  std::uint32_t entry_index) {
  return hashCombine(hashCombine(runtime_seed, action_name_hash), entry_index);
}

}  // namespace iface::anim
