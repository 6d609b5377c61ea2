// "Did you mean ...?" for misspelt block types, parameters, ports and block names.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sensorflow::runtime {

/// Optimal-string-alignment distance (Levenshtein plus adjacent transpositions), case-insensitive.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `name`, or "" when none is close enough to be a plausible typo
/// (distance at most a third of the longer name, and at least one shared letter position).
std::string nearest_name(std::string_view name, const std::vector<std::string>& candidates);

/// " (did you mean 'x'?)" or, when nothing is close, " (known: a, b, c)" for short lists.
std::string suggestion(std::string_view name, const std::vector<std::string>& candidates);

} // namespace sensorflow::runtime
