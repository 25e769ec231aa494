#pragma once
// "Did you mean": the known names nearest to a misspelt one, for error messages.

#include <string>
#include <vector>

namespace sarbench {

/// Edit distance (insertions, deletions, substitutions; case-insensitive).
int edit_distance(const std::string& a, const std::string& b);

/// The names of `known` within a small edit distance of `word` (at most 2, or a third of its length; for
/// "family:name" the name alone counts too), or that start with it; nearest first, at most `max_names`.
std::vector<std::string> nearest_names(const std::string& word, const std::vector<std::string>& known,
                                       std::size_t max_names = 3);

/// " (did you mean a or b?)" for the nearest names, or "" when none is near.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& known);

}  // namespace sarbench
