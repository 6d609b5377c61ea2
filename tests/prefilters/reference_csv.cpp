#include "reference_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sensorflow::dsp::test {
namespace {

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> fields;
    std::stringstream s(line);
    std::string field;
    while (std::getline(s, field, ',')) fields.push_back(field);
    return fields;
}

} // namespace

std::size_t CsvTable::column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("reference file has no column " + name);
    return static_cast<std::size_t>(it - header.begin());
}

std::vector<double> CsvTable::numbers(const std::string& name) const {
    const std::size_t c = column(name);
    std::vector<double> values;
    values.reserve(rows.size());
    for (const auto& row : rows) values.push_back(to_double(row.at(c)));
    return values;
}

double to_double(const std::string& text) {
    double value = 0.0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error != std::errc() || end != text.data() + text.size())
        throw std::runtime_error("not a number in a reference file: '" + text + "'");
    return value;
}

CsvTable read_reference(const std::string& name) {
    const std::string path = std::string(SENSORFLOW_REFERENCE_DIR) + "/filters/" + name;
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open reference file " + path);
    CsvTable table;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        if (table.header.empty())
            table.header = split(line);
        else
            table.rows.push_back(split(line));
    }
    return table;
}

Sos read_reference_sos(const std::string& name) {
    Sos sos;
    for (const auto& row : read_reference("filter_" + name + "_sos.csv").rows) {
        SosSection s;
        for (std::size_t i = 0; i < 6; ++i) s[i] = to_double(row.at(i));
        sos.push_back(s);
    }
    return sos;
}

std::vector<double> reference_input() {
    return read_reference("input.csv").numbers("x");
}

double relative_max_error(std::span<const double> actual, std::span<const double> expected) {
    if (actual.size() != expected.size()) return INFINITY;
    double scale = 0.0, error = 0.0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
        scale = std::max(scale, std::abs(expected[i]));
        const double difference = std::abs(actual[i] - expected[i]);
        if (!(difference <= error)) error = difference; // keeps a NaN
    }
    if (std::isnan(error)) return INFINITY;
    return scale > 0.0 ? error / scale : error;
}

} // namespace sensorflow::dsp::test
