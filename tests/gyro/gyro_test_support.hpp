// Runs the gyro source into a CSV file and reads the columns back; small statistics helpers.
#pragma once

#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

#include <map>
#include <string>
#include <vector>

namespace sensorflow::testing {

using Columns = std::map<std::string, std::vector<double>>;

/// Every one of the gyro's outputs.
const std::vector<std::string>& gyro_ports();

/// The gyro block with `params` (TOML lines), the given ports written to CSV and read back.
Columns simulate_gyro(const std::string& params, const std::vector<std::string>& ports,
                      std::size_t chunk_size = 0);

/// `params` plus lines that switch off every error term it does not set, so that a test sees the
/// terms it studies alone; the terms in `keep` stay at their defaults.
std::string with_terms_off(const std::string& params, const std::vector<std::string>& keep = {});

/// doctest::Approx relative to the expected value alone: doctest's own adds 1 to the scale of
/// the tolerance, which makes `epsilon` an absolute tolerance for values much below 1.
inline doctest::Approx rel(double expected) {
    return doctest::Approx(expected).scale(0);
}

double mean(const std::vector<double>& x);
/// Population variance (divides by n).
double variance(const std::vector<double>& x);
double lag1_correlation(const std::vector<double>& x);
std::vector<double> differences(const std::vector<double>& x);

} // namespace sensorflow::testing
