#include "timing_test_data.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

namespace sensorflow::testing {

std::vector<double> irregular_times(std::size_t n, double t0, double min_step, double max_step,
                                    std::uint32_t seed, const std::vector<std::size_t>& gaps_after,
                                    double gap_s) {
    std::mt19937 rng(seed);
    std::vector<double> t(n);
    t[0] = t0;
    for (std::size_t i = 1; i < n; ++i) {
        const double u = static_cast<double>(rng()) / 4294967296.0;
        double step = min_step + (max_step - min_step) * u;
        for (std::size_t g : gaps_after)
            if (g + 1 == i) step = gap_s;
        t[i] = t[i - 1] + step;
    }
    return t;
}

void write_timed_csv(const std::filesystem::path& file, const std::string& column,
                     const std::vector<double>& t, const std::vector<double>& v) {
    std::string text = "t," + column + "\n";
    char buf[64];
    for (std::size_t i = 0; i < t.size(); ++i) {
        text.append(buf, std::to_chars(buf, buf + sizeof buf, t[i]).ptr);
        text += ",";
        if (!std::isnan(v[i])) text.append(buf, std::to_chars(buf, buf + sizeof buf, v[i]).ptr);
        text += "\n";
    }
    write_file(file, text);
}

std::string figure_unit(const runtime::RunResult& r, const std::string& block,
                        const std::string& name) {
    for (const auto& report : r.reports)
        if (report.block == block)
            for (const auto& f : report.figures)
                if (f.name == name) return f.unit;
    return "?";
}

std::string printed(const runtime::RunResult& r, const std::string& block) {
    std::string out;
    for (const auto& report : r.reports)
        if (report.block == block)
            for (const auto& line : report.lines) out += line + "\n";
    return out;
}

} // namespace sensorflow::testing
