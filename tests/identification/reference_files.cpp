#include "reference_files.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sensorflow::identification::test {

std::string reference_path(const std::string& file_name) {
    return std::string(SENSORFLOW_REFERENCE_DIR) + "/identification/" + file_name;
}

namespace {

std::ifstream open(const std::string& file_name) {
    std::ifstream in(reference_path(file_name));
    if (!in) throw std::runtime_error("cannot open reference file " + reference_path(file_name));
    return in;
}

} // namespace

std::vector<double> read_series(const std::string& file_name) {
    auto in = open(file_name);
    std::vector<double> values;
    for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] == '#') continue;
        values.push_back(std::stod(line));
    }
    return values;
}

std::vector<std::vector<std::string>> read_rows(const std::string& file_name) {
    auto in = open(file_name);
    std::vector<std::vector<std::string>> rows;
    bool header = true;
    for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] == '#') continue;
        if (header) {
            header = false;
            continue;
        }
        std::vector<std::string> fields;
        std::stringstream ss(line);
        for (std::string field; std::getline(ss, field, ',');) fields.push_back(field);
        rows.push_back(std::move(fields));
    }
    return rows;
}

KeyedReference read_keyed_reference(const std::string& file_name) {
    KeyedReference reference;
    for (const auto& row : read_rows(file_name)) {
        if (row.size() != 4) throw std::runtime_error("malformed row in " + file_name);
        auto& values = reference[{row[0], row[1]}];
        const auto index = std::stoul(row[2]);
        if (values.size() <= index) values.resize(index + 1);
        values[index] = std::stod(row[3]);
    }
    return reference;
}

} // namespace sensorflow::identification::test
