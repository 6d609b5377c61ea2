// Where a value was written: a graph file position, or the command line.
#pragma once

#include <cstdint>
#include <string>

namespace sensorflow {

struct SourceLocation {
    std::string file; ///< graph file path, or "command line"
    std::uint32_t line = 0;
    std::uint32_t column = 0;

    bool known() const { return !file.empty(); }
    /// "file:line:column", or "file" when the line is not known.
    std::string str() const {
        if (line == 0) return file;
        return file + ":" + std::to_string(line) + ":" + std::to_string(column);
    }
};

} // namespace sensorflow
