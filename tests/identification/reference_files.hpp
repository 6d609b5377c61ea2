// Readers for the reference vectors that scripts/reference/identification_*.py write.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace sensorflow::identification::test {

/// Path of a file in tests/reference/identification.
std::string reference_path(const std::string& file_name);

/// One number per line ('#' lines skipped).
std::vector<double> read_series(const std::string& file_name);

/// Rows of a comma-separated file with a header line, as strings ('#' lines skipped).
std::vector<std::vector<std::string>> read_rows(const std::string& file_name);

/// arma_reference.csv as (series, quantity) -> values in index order.
using KeyedReference = std::map<std::pair<std::string, std::string>, std::vector<double>>;
KeyedReference read_keyed_reference(const std::string& file_name);

} // namespace sensorflow::identification::test
