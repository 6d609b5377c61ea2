// Streaming reader of delimited text: reads the file in large blocks and parses only the
// columns asked for with std::from_chars, so memory stays constant whatever the file's size.
#pragma once

#include <sensorflow/errors.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sensorflow::sources {

enum class MissingValues { keep_nan, error, skip_row };

struct CsvFormat {
    char delimiter = ',';
    bool header = true;
    std::size_t skip_rows = 0; ///< lines skipped before the header (or the first data row)
    std::string comment = "#"; ///< lines starting with this are ignored; empty: none
    MissingValues missing = MissingValues::keep_nan;
    bool decimal_comma = false; ///< "1,5" is 1.5 (with a delimiter other than ',')
};

class CsvReader {
public:
    /// Opens the file and reads the header. `columns` are names (with a header) or 1-based
    /// numbers written as strings ("3"). Throws DataError/ConfigError on a bad file or column.
    CsvReader(std::filesystem::path path, CsvFormat format,
              const std::vector<std::string>& columns);
    ~CsvReader();
    CsvReader(const CsvReader&) = delete;
    CsvReader& operator=(const CsvReader&) = delete;

    /// Parses up to `max_rows` rows; row r's value of selected column c goes to values[c][r].
    /// Returns the number of rows parsed: fewer than max_rows only at the end of the file.
    /// `lines`, when given, receives each row's line number in the file.
    std::size_t read(std::size_t max_rows, const std::vector<double*>& values,
                     std::vector<std::uint64_t>* lines = nullptr);

    const std::vector<std::string>& header() const { return header_; }
    std::uint64_t line_number() const { return line_; }
    std::uint64_t skipped_rows() const { return skipped_; }
    const std::filesystem::path& path() const { return path_; }

private:
    void read_header(const std::vector<std::string>& columns);
    bool next_line(std::string_view& line);
    bool parse_plain(std::string_view line, const std::vector<double*>& values,
                     std::size_t row) const;
    [[noreturn]] void fail(std::size_t field, std::string_view text, const std::string& why) const;

    std::filesystem::path path_;
    CsvFormat format_;
    std::FILE* file_ = nullptr;
    std::vector<char> buffer_;
    std::size_t begin_ = 0, end_ = 0;
    bool eof_ = false;
    std::uint64_t line_ = 0, skipped_ = 0;
    std::vector<std::string> header_;
    std::vector<std::size_t> field_of_; // selected column -> field index
    std::vector<std::size_t> wanted_;   // field index -> selected column + 1 (0: unused)
    std::size_t fields_needed_ = 0;
    std::vector<std::string_view> fields_; // scratch for one line
    char number_[64] = {};                 // a cell with its decimal comma made a point
    // One-column files: empty lines are missing samples (trailing ones are not rows).
    bool blank_is_row_ = false, held_ = false;
    std::uint64_t blank_pending_ = 0, blank_ready_ = 0, blank_first_line_ = 0;
    std::string_view held_line_; // the line after empty ones, parsed after them
};

} // namespace sensorflow::sources
