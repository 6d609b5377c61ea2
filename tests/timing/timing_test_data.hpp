// Generated irregular recordings with known truth, and small helpers for the timing tests.
#pragma once

#include "../runtime/graph_test_support.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace sensorflow::testing {

/// Irregular times from t0: steps drawn uniformly in [min_step, max_step] (seeded), with
/// `gap_s` inserted after every sample listed in `gaps_after`.
std::vector<double> irregular_times(std::size_t n, double t0, double min_step, double max_step,
                                    std::uint32_t seed,
                                    const std::vector<std::size_t>& gaps_after = {},
                                    double gap_s = 0.0);

/// Writes "t,<column>" rows (shortest round-trip numbers; NaN as an empty cell).
void write_timed_csv(const std::filesystem::path& file, const std::string& column,
                     const std::vector<double>& t, const std::vector<double>& v);

/// The unit of figure `name` of block `block` ("?" when absent).
std::string figure_unit(const runtime::RunResult& r, const std::string& block,
                        const std::string& name);

/// The printed lines of block `block`, joined by newlines.
std::string printed(const runtime::RunResult& r, const std::string& block);

} // namespace sensorflow::testing
