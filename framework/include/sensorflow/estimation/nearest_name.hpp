// "did you mean ...?" for misspelt component types, parameter names and state names.
#pragma once

#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

namespace sensorflow::estimation {

/// Levenshtein distance; names here are short, so the quadratic table is fine.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = above;
        }
    }
    return row[b.size()];
}

/// A hint naming the closest known name, or listing them all when none is close.
inline std::string did_you_mean(std::string_view wrong, const std::vector<std::string>& known) {
    if (known.empty()) return {};
    auto best = std::min_element(known.begin(), known.end(), [&](const auto& x, const auto& y) {
        return edit_distance(wrong, x) < edit_distance(wrong, y);
    });
    if (edit_distance(wrong, *best) <= std::max<std::size_t>(2, best->size() / 3))
        return "did you mean '" + *best + "'?";
    std::string all;
    for (const auto& k : known) all += (all.empty() ? "" : ", ") + k;
    return "known names: " + all;
}

} // namespace sensorflow::estimation
