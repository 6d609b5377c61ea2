// Reads the scipy reference vectors of tests/reference/filters (written by
// scripts/reference/filters_scipy.py): '#' comment lines, one header line, comma-separated rows.
#pragma once

#include "sensorflow/dsp/sos.hpp"

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace sensorflow::dsp::test {

struct CsvTable {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;

    std::size_t column(const std::string& name) const; ///< throws if absent
    std::vector<double> numbers(const std::string& name) const;
};

/// `name` relative to tests/reference/filters.
CsvTable read_reference(const std::string& name);

double to_double(const std::string& text);

/// The SOS of filtering case `name` (file filter_<name>_sos.csv).
Sos read_reference_sos(const std::string& name);

/// The shared pseudo-random test input.
std::vector<double> reference_input();

/// max |a - b| / max |b|: the error relative to the reference's scale.
double relative_max_error(std::span<const double> actual, std::span<const double> expected);

} // namespace sensorflow::dsp::test
