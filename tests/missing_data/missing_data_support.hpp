// Test recordings with known gaps, and the checks every missing-data policy is held to.
#pragma once

#include "../runtime/graph_test_support.hpp"

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace sensorflow::testing {

/// A 100 Hz test signal (a 0.5 Hz sine of amplitude 1 plus white noise of std 0.05, seeded) of
/// `n` samples, and the same with gaps: missing samples at 0..4 (leading), 1000, 2500, a run
/// 3000..3099 (1 s), and the last three (trailing).
struct GappedSignal {
    std::vector<double> clean, gapped;
    std::vector<std::size_t> gap_ends; ///< index of the first valid sample after each gap
};
GappedSignal gapped_signal(std::size_t n = 6000, unsigned seed = 1);

/// Writes columns (name, values) as a CSV with a header; NaN as an empty cell.
void write_columns(const std::filesystem::path& file, const std::vector<std::string>& names,
                   const std::vector<std::vector<double>>& columns);

/// Column `name` of a CSV written by csv_sink (NaN for "nan" and empty cells).
std::vector<double> read_column(const std::filesystem::path& file, const std::string& name);

/// Positions of the missing samples.
std::vector<std::size_t> missing_positions(const std::vector<double>& v);

/// Largest |a - b| over the samples at least `settle` samples after the end of every gap
/// (and, with `before` > 0, at least that many before the start of the next one); NaN when a
/// compared sample is missing in one of the two.
double largest_difference_after(const std::vector<double>& a, const std::vector<double>& b,
                                const std::vector<double>& gapped, std::size_t settle,
                                std::size_t before = 0);

} // namespace sensorflow::testing
