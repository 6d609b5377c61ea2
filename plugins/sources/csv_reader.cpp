#include "csv_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace sensorflow::sources {

namespace {
constexpr std::size_t block_size = 1 << 20;

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
        s.remove_suffix(1);
    if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
    return s;
}

// Splits a line into at most `max_fields` fields (RFC 4180): a field in double quotes may hold
// the delimiter, and "" inside it is one quote (kept as is: trim() drops the outer quotes, and a
// number never holds one). Returns how many fields were found, or max_fields + 1 for a quoted
// field left open at the end of the line.
std::size_t split_fields(std::string_view line, char delimiter, std::size_t max_fields,
                         std::vector<std::string_view>& fields) {
    std::size_t field = 0, start = 0;
    while (field < max_fields) {
        std::size_t end = start;
        while (end < line.size() && (line[end] == ' ' || line[end] == '\t')) ++end;
        if (end < line.size() && line[end] == '"') {
            for (++end;; ++end) {
                if (end >= line.size()) return max_fields + 1;
                if (line[end] != '"') continue;
                if (end + 1 < line.size() && line[end + 1] == '"') {
                    ++end; // an escaped quote
                    continue;
                }
                break;
            }
        }
        const std::size_t stop = line.find(delimiter, end);
        fields[field++] = line.substr(start, stop == std::string_view::npos ? stop : stop - start);
        if (stop == std::string_view::npos) break;
        start = stop + 1;
    }
    return field;
}

bool is_missing(std::string_view s) {
    return s.empty() || s == "nan" || s == "NaN" || s == "NAN" || s == "NA" || s == "null";
}
} // namespace

CsvReader::CsvReader(std::filesystem::path path, CsvFormat format,
                     const std::vector<std::string>& columns)
    : path_(std::move(path))
    , format_(std::move(format))
    , buffer_(block_size) {
    file_ = std::fopen(path_.c_str(), "rb");
    if (!file_) throw DataError(path_.string() + ": cannot open: " + std::strerror(errno));
    try {
        read_header(columns);
    } catch (...) {
        std::fclose(file_); // no destructor runs for a constructor that throws
        file_ = nullptr;
        throw;
    }
}

void CsvReader::read_header(const std::vector<std::string>& columns) {
    std::string_view line;
    for (std::size_t i = 0; i < format_.skip_rows; ++i)
        if (!next_line(line)) throw DataError(path_.string() + ": file ends within skip_rows");
    if (format_.header) {
        if (!next_line(line)) throw DataError(path_.string() + ": file is empty (no header line)");
        std::vector<std::string_view> names(
            std::count(line.begin(), line.end(), format_.delimiter) + 1);
        const std::size_t count = split_fields(line, format_.delimiter, names.size(), names);
        if (count > names.size())
            throw DataError(path_.string() + ":" + std::to_string(line_) +
                            ": the header has a quoted name that is not closed");
        for (std::size_t i = 0; i < count; ++i) header_.emplace_back(trim(names[i]));
    }
    std::vector<std::string> unknown; // every one, in one message
    for (const std::string& c : columns) {
        std::size_t field = 0;
        auto it = std::find(header_.begin(), header_.end(), c);
        if (it != header_.end()) {
            field = static_cast<std::size_t>(it - header_.begin());
        } else {
            unsigned long number = 0;
            auto [p, ec] = std::from_chars(c.data(), c.data() + c.size(), number);
            if (ec != std::errc() || p != c.data() + c.size() || number == 0) {
                unknown.push_back(c);
                continue;
            }
            field = number - 1;
        }
        field_of_.push_back(field);
        fields_needed_ = std::max(fields_needed_, field + 1);
    }
    if (!unknown.empty()) {
        std::string names, known;
        for (const auto& u : unknown) names += (names.empty() ? "'" : ", '") + u + "'";
        for (const auto& h : header_) known += (known.empty() ? "" : ", ") + h;
        throw ConfigError((unknown.size() == 1 ? "column " : "columns ") + names +
                          (unknown.size() == 1 ? " is" : " are") + " not in " + path_.string() +
                          (header_.empty() ? " (the file has no header: give column numbers from 1)"
                                           : " (columns: " + known + ")"));
    }
    blank_is_row_ = format_.header ? header_.size() == 1 : fields_needed_ == 1;
    wanted_.assign(fields_needed_, 0);
    for (std::size_t c = 0; c < field_of_.size(); ++c) wanted_[field_of_[c]] = c + 1;
    fields_.resize(fields_needed_);
}

CsvReader::~CsvReader() {
    if (file_) std::fclose(file_);
}

bool CsvReader::next_line(std::string_view& line) {
    while (true) {
        const char* start = buffer_.data() + begin_;
        const void* nl = std::memchr(start, '\n', end_ - begin_);
        if (!nl && !eof_) {
            // Move the partial line to the front and read more.
            const std::size_t left = end_ - begin_;
            if (left == buffer_.size()) buffer_.resize(buffer_.size() * 2); // a very long line
            std::memmove(buffer_.data(), buffer_.data() + begin_, left);
            begin_ = 0;
            end_ = left;
            const std::size_t got =
                std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_);
            if (got == 0) {
                if (std::ferror(file_)) throw DataError(path_.string() + ": read error");
                eof_ = true;
            }
            end_ += got;
            continue;
        }
        const std::size_t len =
            nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - start) : end_ - begin_;
        if (!nl && len == 0) return false;
        line = std::string_view(start, len);
        begin_ += len + (nl ? 1 : 0);
        ++line_;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (line_ == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3); // a UTF-8 BOM
        if (line.empty() && blank_is_row_) {
            // In a one-column file an empty cell is an empty line: a missing sample, unless
            // nothing but empty lines follow (the end of the file).
            if (blank_pending_++ == 0) blank_first_line_ = line_;
            continue;
        }
        if (line.empty() || (!format_.comment.empty() && line[0] == format_.comment[0] &&
                             line.starts_with(format_.comment)))
            continue;
        blank_ready_ = blank_pending_;
        blank_pending_ = 0;
        return true;
    }
}

void CsvReader::fail(std::size_t field, std::string_view text, const std::string& why) const {
    std::string column = "column " + std::to_string(field + 1);
    if (field < header_.size()) column += " (" + header_[field] + ")";
    throw DataError(path_.string() + ":" + std::to_string(line_) + ": " + column + ": " + why +
                    (text.empty() ? "" : ": '" + std::string(text.substr(0, 40)) + "'"));
}

// The common row: every wanted field a plain number ending at the delimiter or the line's end.
// Anything else (spaces, quotes, missing values, NaN, a short row) returns false and the row is
// parsed again by the general code in read(), which gives the same numbers and the errors.
bool CsvReader::parse_plain(std::string_view line, const std::vector<double*>& values,
                            std::size_t row) const {
    const char delimiter = format_.delimiter;
    const char* p = line.data();
    const char* const end = p + line.size();
    for (std::size_t f = 0; f < fields_needed_; ++f) {
        const char* stop = end;
        if (wanted_[f]) {
            double v = 0;
            const auto [q, ec] = std::from_chars(p, end, v);
            if (ec != std::errc() || q == p || (q != end && *q != delimiter) || std::isnan(v))
                return false;
            values[wanted_[f] - 1][row] = v;
            stop = q;
        } else if (const void* d = std::memchr(p, delimiter, static_cast<std::size_t>(end - p))) {
            stop = static_cast<const char*>(d);
        }
        if (f + 1 < fields_needed_) {
            if (stop == end) return false; // too few fields: the general code reports it
            p = stop + 1;
        }
    }
    return true;
}

std::size_t CsvReader::read(std::size_t max_rows, const std::vector<double*>& values,
                            std::vector<std::uint64_t>* lines) {
    std::size_t rows = 0;
    if (lines && lines->size() < max_rows) lines->resize(max_rows);
    // from_chars never reads these characters as part of a number, so a number ends at them.
    const bool plain_ok =
        std::string_view(",;\t| ").find(format_.delimiter) != std::string_view::npos;
    std::string_view line;
    while (rows < max_rows) {
        if (blank_ready_ > 0) { // empty lines of a one-column file, before the line held
            if (format_.missing == MissingValues::error) {
                line_ = blank_first_line_;
                fail(0, {}, "missing value (empty line)");
            }
            --blank_ready_;
            if (format_.missing == MissingValues::skip_row) {
                ++skipped_;
                ++blank_first_line_;
                continue;
            }
            for (std::size_t c = 0; c < values.size(); ++c)
                values[c][rows] = std::numeric_limits<double>::quiet_NaN();
            if (lines) (*lines)[rows] = blank_first_line_;
            ++blank_first_line_;
            ++rows;
            continue;
        }
        if (held_) {
            line = held_line_;
            held_ = false;
        } else {
            if (!next_line(line)) break;
            if (blank_ready_ > 0) { // emit those first; this line's view stays valid meanwhile
                held_line_ = line;
                held_ = true;
                continue;
            }
        }
        if (plain_ok && parse_plain(line, values, rows)) {
            if (lines) (*lines)[rows] = line_;
            ++rows;
            continue;
        }
        // Split only as far as the last wanted field.
        const std::size_t field = split_fields(line, format_.delimiter, fields_needed_, fields_);
        if (field > fields_needed_)
            fail(0, {},
                 "a quoted field is not closed on its line (quoted line breaks are not read)");
        if (field < fields_needed_)
            fail(field, {},
                 "the row has only " + std::to_string(field) + " fields (truncated row?)");
        bool skip = false;
        for (std::size_t f = 0; f < fields_needed_; ++f) {
            if (!wanted_[f]) continue;
            std::string_view text = fields_[f];
            const std::string_view inner = trim(text); // spaces and quotes around the number
            const char* first = inner.data();
            const char* last = inner.data() + inner.size();
            // strtod's forms in the C locale: a leading '+', and with decimal = "comma" a comma
            // for the point.
            if (first < last && *first == '+' && last - first > 1 && first[1] != '-') ++first;
            if (format_.decimal_comma) {
                const std::size_t size = std::min<std::size_t>(last - first, sizeof number_);
                std::memcpy(number_, first, size);
                std::replace(number_, number_ + size, ',', '.');
                first = number_;
                last = number_ + size;
            }
            double v = 0;
            auto [p, ec] = std::from_chars(first, last, v);
            const bool parsed = ec == std::errc() && p == last && first != last;
            if (!parsed || std::isnan(v)) {
                const std::string_view cell = trim(text);
                if (ec == std::errc::result_out_of_range) fail(f, cell, "number out of range");
                if (!parsed && !is_missing(cell)) fail(f, cell, "not a number");
                if (format_.missing == MissingValues::error) fail(f, cell, "missing value");
                if (format_.missing == MissingValues::skip_row) {
                    skip = true;
                    break;
                }
                v = std::numeric_limits<double>::quiet_NaN();
            }
            values[wanted_[f] - 1][rows] = v;
        }
        if (skip) {
            ++skipped_;
            continue;
        }
        if (lines) (*lines)[rows] = line_;
        ++rows;
    }
    return rows;
}

} // namespace sensorflow::sources
