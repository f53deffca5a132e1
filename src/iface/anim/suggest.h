// "did you mean" suggestions for misspelt names in the animator's diagnostics.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace iface::anim {

// Levenshtein distance (insertions, deletions, substitutions), bytes.
std::size_t editDistance(std::string_view a, std::string_view b);

// " (did you mean 'X'?)" for the closest candidate when it is close enough to be a typo (at most
// a third of the name's length in edits, at least one), otherwise "". Names shorter than 3 bytes
// get no suggestion.
std::string didYouMean(std::string_view name, std::span<const std::string_view> candidates);
std::string didYouMean(std::string_view name, std::span<const std::string> candidates);

}  // namespace iface::anim
