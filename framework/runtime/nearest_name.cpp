#include "runtime/nearest_name.hpp"

#include <algorithm>
#include <cctype>
#include <numeric>

namespace sensorflow::runtime {

std::size_t edit_distance(std::string_view a, std::string_view b) {
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::size_t> prev2(m + 1), prev(m + 1), cur(m + 1);
    std::iota(prev.begin(), prev.end(), std::size_t{0});
    auto lower = [](char c) {
        return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    };
    for (std::size_t i = 1; i <= n; ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= m; ++j) {
            const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
            if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
                lower(a[i - 2]) == lower(b[j - 1]))
                cur[j] = std::min(cur[j], prev2[j - 2] + 1);
        }
        std::swap(prev2, prev);
        std::swap(prev, cur);
    }
    return prev[m];
}

std::string nearest_name(std::string_view name, const std::vector<std::string>& candidates) {
    std::string best;
    std::size_t best_distance = static_cast<std::size_t>(-1);
    for (const std::string& c : candidates) {
        const std::size_t d = edit_distance(name, c);
        if (d < best_distance) {
            best_distance = d;
            best = c;
        }
    }
    if (best.empty()) return {};
    const std::size_t longer = std::max(name.size(), best.size());
    // A prefix match ("cutoff" for "cutoff_hz") is a likely slip even when far in edits.
    const bool prefix = best.size() > name.size() ? best.starts_with(name) : name.starts_with(best);
    if (best_distance * 3 <= longer + 1 || (prefix && std::min(name.size(), best.size()) >= 3))
        return best;
    return {};
}

std::string suggestion(std::string_view name, const std::vector<std::string>& candidates) {
    if (std::string near = nearest_name(name, candidates); !near.empty())
        return "did you mean '" + near + "'?";
    if (candidates.empty()) return {};
    if (candidates.size() <= 12) {
        std::string list;
        for (const std::string& c : candidates) list += (list.empty() ? "" : ", ") + c;
        return "known: " + list;
    }
    return {};
}

} // namespace sensorflow::runtime
