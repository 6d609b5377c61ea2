// Test helper: reads a reference CSV written by scripts/reference/*.py (one header line, numbers,
// "nan" for missing values) into columns by name.
#pragma once

#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace sensorflow::test {

struct ReferenceTable {
    std::vector<std::string> names;
    std::vector<std::vector<double>> rows;

    std::size_t column(const std::string& name) const {
        for (std::size_t i = 0; i < names.size(); ++i)
            if (names[i] == name) return i;
        FAIL("no column " << name);
        return 0;
    }
    double at(std::size_t row, const std::string& name) const {
        return rows.at(row).at(column(name));
    }
};

inline ReferenceTable read_reference_csv(const std::string& relative) {
    const std::string path = std::string(SENSORFLOW_REFERENCE_DIR) + "/" + relative;
    std::ifstream in(path);
    REQUIRE_MESSAGE(in.good(), "cannot open " << path);
    ReferenceTable table;
    std::string line;
    std::getline(in, line);
    std::stringstream header(line);
    for (std::string name; std::getline(header, name, ',');) table.names.push_back(name);
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        std::vector<double> row;
        std::stringstream cells(line);
        for (std::string cell; std::getline(cells, cell, ',');)
            row.push_back(std::strtod(cell.c_str(), nullptr));
        REQUIRE(row.size() == table.names.size());
        table.rows.push_back(std::move(row));
    }
    return table;
}

} // namespace sensorflow::test
