// Near-miss suggestions for misspelt keys and names ("tabels" -> "tables").
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace shake::config {

/// Levenshtein distance between two strings (case-sensitive).
int edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word` if it is a plausible typo of it (distance <= max(1, len/3)),
/// else an empty string.
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace shake::config
