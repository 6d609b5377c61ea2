#include "missing_data_support.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

namespace sensorflow::testing {

GappedSignal gapped_signal(std::size_t n, unsigned seed) {
    GappedSignal s;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.05);
    for (std::size_t i = 0; i < n; ++i)
        s.clean.push_back(std::sin(2 * std::numbers::pi * 0.5 * static_cast<double>(i) / 100.0) +
                          noise(rng));
    s.gapped = s.clean;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < 5; ++i) s.gapped[i] = nan;
    s.gapped[1000] = s.gapped[2500] = nan;
    for (std::size_t i = 3000; i < 3100; ++i) s.gapped[i] = nan;
    for (std::size_t i = n - 3; i < n; ++i) s.gapped[i] = nan;
    s.gap_ends = {5, 1001, 2501, 3100};
    return s;
}

void write_columns(const std::filesystem::path& file, const std::vector<std::string>& names,
                   const std::vector<std::vector<double>>& columns) {
    std::ofstream out(file);
    for (std::size_t c = 0; c < names.size(); ++c) out << (c ? "," : "") << names[c];
    out << "\n";
    out.precision(17);
    for (std::size_t r = 0; r < columns[0].size(); ++r) {
        for (std::size_t c = 0; c < columns.size(); ++c) {
            if (c) out << ",";
            if (!std::isnan(columns[c][r])) out << columns[c][r];
        }
        out << "\n";
    }
}

std::vector<double> read_column(const std::filesystem::path& file, const std::string& name) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    std::size_t index = 0, found = std::string::npos;
    {
        std::stringstream header(line);
        for (std::string cell; std::getline(header, cell, ','); ++index)
            if (cell == name) found = index;
    }
    if (found == std::string::npos) throw std::runtime_error("no column " + name);
    std::vector<double> values;
    while (std::getline(in, line)) {
        std::stringstream row(line);
        std::string cell;
        for (std::size_t i = 0; i <= found; ++i) std::getline(row, cell, ',');
        values.push_back(cell.empty() || cell == "nan" ? std::nan("") : std::stod(cell));
    }
    return values;
}

std::vector<std::size_t> missing_positions(const std::vector<double>& v) {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < v.size(); ++i)
        if (std::isnan(v[i])) out.push_back(i);
    return out;
}

double largest_difference_after(const std::vector<double>& a, const std::vector<double>& b,
                                const std::vector<double>& gapped, std::size_t settle,
                                std::size_t before) {
    double worst = 0.0;
    std::size_t since_gap = 0; // samples since the last missing one (large at the start)
    std::size_t next_gap = 0;  // index of the next missing sample at or after i
    for (std::size_t i = 0; i < a.size(); ++i) {
        since_gap = std::isnan(gapped[i]) ? 0 : (i == 0 ? settle : since_gap + 1);
        if (next_gap < i || (next_gap == i && !std::isnan(gapped[i]))) {
            next_gap = i;
            while (next_gap < gapped.size() && !std::isnan(gapped[next_gap])) ++next_gap;
        }
        if (std::isnan(gapped[i]) || since_gap < settle) continue;
        if (before > 0 && next_gap < gapped.size() && next_gap - i < before) continue;
        if (std::isnan(a[i]) || std::isnan(b[i])) return std::nan("");
        worst = std::max(worst, std::abs(a[i] - b[i]));
    }
    return worst;
}

} // namespace sensorflow::testing
