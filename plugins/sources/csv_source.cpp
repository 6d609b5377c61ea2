#include "csv_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace sensorflow::sources {

namespace {
double time_unit_scale(const std::string& unit) {
    if (unit == "s") return 1.0;
    if (unit == "ms") return 1e-3;
    if (unit == "us") return 1e-6;
    if (unit == "ns") return 1e-9;
    return 0.0;
}
} // namespace

BlockSpec CsvSource::spec() {
    return BlockSpec(
               "csv_source",
               "Reads columns of a CSV file as streams (one output per column, named after it).\n\n"
               "Rows are read in blocks, so any file size works in constant memory. A bad "
               "number is an error naming the file, line and column. Fields follow RFC 4180 "
               "(a field in double quotes may hold the delimiter); numbers are what strtod "
               "reads in the C locale (1e3, +2.5E+2, inf), quoted or not; a UTF-8 byte-order "
               "mark is skipped.")
        .outputs_named_by("columns", "the column's values")
        .output_groups_named_by("streams")
        .param(ParamSpec::input_file("path", "the CSV file"))
        .param(ParamSpec::input_files(
            "paths", "instead of path: files with the same columns read one after the other as "
                     "one recording, each after a missing sample (a time column's times go on "
                     "from the previous file's, shifted like a clock reset under split)"))
        .param(ParamSpec::any("columns",
                              "columns to read as one-channel streams: names from the header, "
                              "or numbers from 1"))
        .param(ParamSpec::table(
            "streams", "multichannel streams, each a list of columns, e.g. gyro = [\"gyro_x\", "
                       "\"gyro_y\", \"gyro_z\"]; the channels are named after the columns "
                       "without the part they share (x, y, z)"))
        .param(ParamSpec::table("stream_units",
                                "unit of each multichannel stream, e.g. gyro = \"deg/s\""))
        .param(ParamSpec::real("sample_rate_hz",
                               "sample rate, when there is no time column (nominal otherwise)")
                   .in_unit("Hz")
                   .above(0))
        .param(ParamSpec::string("time_column",
                                 "column holding each row's time; makes the streams irregular"))
        .param(ParamSpec::string("time_unit", "unit of the time column")
                   .default_to("s")
                   .one_of({"s", "ms", "us", "ns"}))
        .param(ParamSpec::string("bad_time",
                                 "time faults (empty or infinite times, duplicates, steps back, "
                                 "a wild value far ahead of its neighbours): error stops at the "
                                 "first with its line; drop drops the faulty rows (after a step "
                                 "back, every row until the times pass it again); split drops "
                                 "single bad rows and starts a new segment at a clock reset, its "
                                 "times shifted to go on after one missing sample. Every fault "
                                 "is reported with its line")
                   .default_to("error")
                   .one_of({"error", "drop", "split"}))
        .param(ParamSpec::strings("units", "unit of each column, in the order of `columns`"))
        .param(ParamSpec::boolean("header", "the first line names the columns").default_to(true))
        .param(ParamSpec::string("delimiter", "field separator (one character)").default_to(","))
        .param(ParamSpec::string("decimal", "decimal separator of the numbers: point, or comma "
                                            "(1,5 = 1.5; needs another delimiter, e.g. \";\")")
                   .default_to("point")
                   .one_of({"point", "comma"}))
        .param(ParamSpec::integer("skip_rows", "lines to skip before the header")
                   .default_to(0)
                   .at_least(0))
        .param(
            ParamSpec::string("missing", "empty or NaN cells: keep as NaN, error, or skip the row")
                .default_to("keep")
                .one_of({"keep", "error", "skip_row"}));
}

void CsvSource::start(StartContext& ctx) {
    const Parameters& p = ctx.params();
    if (p.has("path") == p.has("paths"))
        throw ConfigError(std::string("csv_source reads ") +
                              (p.has("path") ? "path or paths, not both" : "no file"),
                          p.has("path") ? p.where("paths") : p.block_location(),
                          "give path = \"recording.csv\", or paths = [\"a.csv\", \"b.csv\"]");
    if (p.has("path"))
        paths_.push_back(p.string("path"));
    else
        for (const std::string& file : p.strings("paths")) paths_.push_back(file);
    // Independent problems are reported together (ctx.problem), before the file is opened.
    auto column_name = [&](const Value& c) -> std::optional<std::string> {
        if (c.is_string()) return c.as_string();
        if (c.is_integer() && c.as_integer() >= 1) return std::to_string(c.as_integer());
        ctx.problem(
            ConfigError("a column is a name or a number from 1, not " + c.to_toml(), c.where()));
        return std::nullopt;
    };
    std::size_t scalar_columns = 0;
    if (p.has("columns")) {
        const Value& cols = p.value("columns");
        if (!cols.is_array() || cols.as_array().empty())
            p.fail("columns", "must be a non-empty list of column names or numbers",
                   "e.g. columns = [\"gyro_z\"]");
        for (const Value& c : cols.as_array()) {
            const std::size_t port = scalar_columns++;
            if (auto name = column_name(c)) {
                channel_of_.push_back({port, 0});
                columns_.push_back(*name);
            }
        }
    }
    std::vector<std::vector<std::string>> groups;
    if (p.has("streams")) {
        std::size_t port = ctx.output_count() - p.value("streams").as_table().size();
        for (const auto& [key, list] : p.value("streams").as_table()) {
            if (!list.is_array() || list.as_array().empty()) {
                ctx.problem(ConfigError("streams." + key + " must be a non-empty list of columns",
                                        list.where(), "e.g. gyro = [\"gx\", \"gy\", \"gz\"]"));
                ++port;
                continue;
            }
            groups.emplace_back();
            for (const Value& c : list.as_array())
                if (auto name = column_name(c)) {
                    channel_of_.push_back({port, groups.back().size()});
                    groups.back().push_back(*name);
                    columns_.push_back(*name);
                }
            ++port;
        }
    }
    if (columns_.empty() && !ctx.has_problems())
        throw ConfigError("csv_source reads nothing: give columns or streams", p.block_location(),
                          "add columns = [\"gyro_z\"], or streams = { gyro = [\"gx\", \"gy\", "
                          "\"gz\"] }");
    const std::string delimiter = p.string("delimiter");
    if (delimiter.size() != 1)
        ctx.problem(
            p.error("delimiter", "must be exactly one character", "e.g. delimiter = \";\""));
    format_.delimiter = delimiter.empty() ? ',' : delimiter[0];
    format_.decimal_comma = p.string("decimal") == "comma";
    if (format_.decimal_comma && format_.delimiter == ',')
        ctx.problem(p.error("decimal", "a decimal comma needs another field delimiter",
                            "add delimiter = \";\" (the usual pair)"));
    format_.header = p.boolean("header");
    format_.skip_rows = static_cast<std::size_t>(p.integer("skip_rows"));
    const std::string& missing = p.string("missing");
    format_.missing = missing == "error"      ? MissingValues::error
                      : missing == "skip_row" ? MissingValues::skip_row
                                              : MissingValues::keep_nan;
    has_time_ = p.has("time_column");
    time_scale_ = time_unit_scale(p.string("time_unit"));
    const std::string& bad_time = p.string("bad_time");
    const BadTimePolicy time_policy = bad_time == "drop"    ? BadTimePolicy::drop
                                      : bad_time == "split" ? BadTimePolicy::split
                                                            : BadTimePolicy::error;
    if (!has_time_ && !p.has("sample_rate_hz"))
        ctx.problem(ConfigError(
            "csv_source needs sample_rate_hz, or a time_column to take time from",
            p.block_location(), "add sample_rate_hz = 100 (say), or time_column = \"time_s\""));
    std::vector<std::string> units;
    if (p.has("units")) {
        units = p.strings("units");
        if (units.size() != scalar_columns)
            ctx.problem(p.error("units", "has " + std::to_string(units.size()) + " entries for " +
                                             std::to_string(scalar_columns) + " columns"));
    }
    std::vector<std::string> group_units(groups.size());
    if (p.has("stream_units")) {
        const auto& table = p.value("stream_units").as_table();
        for (const auto& [key, unit] : table) {
            const auto& names = p.value("streams").as_table();
            std::size_t g = 0;
            while (g < names.size() && names[g].first != key) ++g;
            if (g == names.size() || !unit.is_string())
                ctx.problem(ConfigError("stream_units." + key +
                                            (g == names.size() ? " names no stream of streams"
                                                               : " must be a unit string"),
                                        unit.where(), "e.g. stream_units = { gyro = \"deg/s\" }"));
            else if (g < group_units.size())
                group_units[g] = unit.as_string();
        }
    }
    if (ctx.has_problems()) return;
    const std::vector<std::string> names = columns_;
    if (has_time_) columns_.push_back(p.string("time_column"));

    // Open now (also in a dry run: reading is harmless) so that a missing column is reported
    // before anything runs, at the `columns` parameter.
    // Every file's header is read now, so that a column missing from the last file stops the
    // run before it starts.
    const std::string path_key = p.has("path") ? "path" : "paths";
    for (file_ = paths_.size(); file_-- > 0;) {
        try {
            open();
        } catch (const ConfigError& e) {
            throw ConfigError(e.what(), paths_.size() > 1 ? p.where(path_key) : p.where("columns"));
        } catch (const DataError& e) {
            throw ConfigError(e.what(), p.where(path_key));
        }
    }
    file_ = 0;

    double rate = p.has("sample_rate_hz") ? p.real("sample_rate_hz") : 0.0;
    double start_time = 0.0;
    targets_.assign(columns_.size(), nullptr);
    if (has_time_) {
        // The first rows give the start time and, unless given, a nominal rate (the median step)
        // for display and for blocks that need one; the real times travel with the samples.
        // They are read once, by the reader the run goes on with, so a pipe works too.
        scratch_chunk_ = std::max<std::size_t>(ctx.chunk_size(), probe_rows);
        scratch_.assign(columns_.size() * scratch_chunk_, 0.0);
        for (std::size_t c = 0; c < columns_.size(); ++c)
            targets_[c] = scratch_.data() + c * scratch_chunk_;
        try {
            preread_ = reader_->read(probe_rows, targets_, &lines_);
        } catch (const DataError& e) {
            throw ConfigError(e.what(), p.where(path_key));
        }
        preread_short_ = preread_ < probe_rows;
        const double* t = scratch_.data() + (columns_.size() - 1) * scratch_chunk_;
        const std::size_t n = preread_;
        if (n > 0 && std::isfinite(t[0])) start_time = t[0] * time_scale_;
        std::vector<double> steps;
        for (std::size_t i = 1; i < n; ++i)
            if (t[i] > t[i - 1]) steps.push_back((t[i] - t[i - 1]) * time_scale_);
        if (steps.empty() && rate == 0.0)
            throw ConfigError(paths_[0].string() +
                                  ": cannot tell a sample rate from the time column "
                                  "(fewer than two increasing times)",
                              p.where("time_column"), "give sample_rate_hz");
        std::nth_element(steps.begin(),
                         steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                         steps.end());
        if (rate == 0.0) rate = 1.0 / steps[steps.size() / 2];
    }
    for (std::size_t g = 0; g < groups.size(); ++g)
        ctx.set_output_channels(scalar_columns + g, groups[g].size());
    for (std::size_t c = 0; c < channel_of_.size(); ++c) {
        const auto [port, channel] = channel_of_[c];
        StreamInfo& s = ctx.output(port, channel);
        s.sample_rate_hz = rate;
        s.timing = has_time_ ? Timing::irregular : Timing::uniform;
        s.start_time_s = start_time;
        s.name = names[c];
        if (port < scalar_columns) {
            s.unit = units.empty() ? std::string() : units[port];
        } else {
            s.unit = group_units[port - scalar_columns];
            s.channel = channel_names(groups[port - scalar_columns])[channel];
        }
    }
    if (has_time_) {
        faults_.emplace(time_policy, 1.0 / rate, paths_[0].string(), columns_.back());
        held_values_.assign(columns_.size() - 1, 0.0);
    }
}

// The part of a group's column names that tells them apart: gyro_x_dps, gyro_y_dps -> x, y
// (the names themselves when that leaves nothing, or two alike).
std::vector<std::string> CsvSource::channel_names(const std::vector<std::string>& columns) {
    if (columns.size() < 2) return columns;
    std::size_t prefix = columns[0].size(), suffix = columns[0].size();
    for (const std::string& c : columns) {
        prefix = std::min(prefix, c.size());
        suffix = std::min(suffix, c.size());
        while (prefix > 0 && c.compare(0, prefix, columns[0], 0, prefix) != 0) --prefix;
        while (suffix > 0 && c.compare(c.size() - suffix, suffix, columns[0],
                                       columns[0].size() - suffix, suffix) != 0)
            --suffix;
    }
    std::vector<std::string> names;
    for (const std::string& c : columns) {
        if (prefix + suffix >= c.size()) return columns;
        names.push_back(c.substr(prefix, c.size() - prefix - suffix));
    }
    for (std::size_t i = 0; i < names.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
            if (names[i] == names[j]) return columns;
    return names;
}

void CsvSource::open() {
    reader_ = std::make_unique<CsvReader>(paths_[file_], format_, columns_);
}

bool CsvSource::open_next_file() {
    if (file_ + 1 >= paths_.size()) return false;
    skipped_in_earlier_files_ += reader_->skipped_rows();
    ++file_;
    open();
    return true;
}

void CsvSource::process(ProcessContext& ctx) {
    if (has_time_) return process_timed(ctx);
    const std::size_t room = ctx.out(0).size();
    std::size_t n = 0;
    while (n < room) {
        if (seam_pending_) {
            for (std::size_t c = 0; c < columns_.size(); ++c) out(ctx, c)[n] = missing_sample;
            ++n;
            seam_pending_ = false;
            continue;
        }
        for (std::size_t c = 0; c < columns_.size(); ++c) targets_[c] = out(ctx, c).data() + n;
        n += reader_->read(room - n, targets_);
        if (n == room) break;
        // read() stops short only at the end of a file
        if (!open_next_file()) {
            ctx.produce_all(n);
            ctx.finish_stream();
            return;
        }
        seam_pending_ = true;
    }
    ctx.produce_all(n);
}

// Rows are read into scratch columns and go out as the time-fault filter accepts them; a call
// reads on until its output is full or the file ends, so a long run of dropped rows never looks
// like a stalled source. Rows beyond the output's room (a held row and a segment break can add
// two) wait in a small queue for the next call.
void CsvSource::process_timed(ProcessContext& ctx) {
    const std::size_t outputs = columns_.size() - 1;
    const std::size_t room = ctx.out(0).size();
    std::size_t n = 0;
    auto emit = [&](const double* values, std::size_t stride, double t) {
        if (n < room) {
            for (std::size_t c = 0; c < outputs; ++c) {
                out(ctx, c)[n] = values ? values[c * stride] : missing_sample;
                if (channel_of_[c].second == 0) ctx.out_time(channel_of_[c].first)[n] = t;
            }
            ++n;
            return;
        }
        for (std::size_t c = 0; c < outputs; ++c)
            queue_.push_back(values ? values[c * stride] : missing_sample);
        queue_.push_back(t);
    };
    while (queue_head_ < queue_.size() && n < room) {
        emit(queue_.data() + queue_head_, 1, queue_[queue_head_ + outputs]);
        queue_head_ += outputs + 1;
    }
    if (queue_head_ == queue_.size()) {
        queue_.clear();
        queue_head_ = 0;
    }
    const std::size_t chunk = scratch_chunk_;
    const double* times = scratch_.data() + (columns_.size() - 1) * chunk;
    std::uint64_t batch_first = next_row_;
    auto accept = [&](std::uint64_t row, const TimeFaultFilter::Accepted& a) {
        if (a.break_before) emit(nullptr, 0, a.break_time);
        if (row >= batch_first) {
            const std::size_t r = static_cast<std::size_t>(row - batch_first);
            emit(scratch_.data() + r, chunk, a.time);
        } else {
            emit(held_values_.data(), 1, a.time);
        }
    };
    while (n < room && !at_end_) {
        std::size_t raw = 0;
        bool file_ended = false;
        if (preread_ > 0 || preread_short_) { // the rows start() read, first
            raw = preread_;
            file_ended = preread_short_;
            preread_ = 0;
            preread_short_ = false;
        } else {
            const std::size_t want = std::min(room - n, chunk);
            for (std::size_t c = 0; c < columns_.size(); ++c)
                targets_[c] = scratch_.data() + c * chunk;
            raw = reader_->read(want, targets_, &lines_);
            file_ended = raw < want;
        }
        batch_first = next_row_;
        for (std::size_t r = 0; r < raw;) {
            // Runs of rows without a fault go out in bulk; the others one by one.
            const std::size_t plain =
                queue_.empty() ? faults_->accept_plain(times + r, std::min(raw - r, room - n),
                                                       time_scale_, lines_.data() + r)
                               : 0;
            if (plain > 0) {
                const double shift = faults_->shift();
                for (std::size_t c = 0; c < outputs; ++c) {
                    std::memcpy(out(ctx, c).data() + n, scratch_.data() + c * chunk + r,
                                plain * sizeof(double));
                    if (channel_of_[c].second != 0) continue;
                    double* out_time = ctx.out_time(channel_of_[c].first).data() + n;
                    for (std::size_t i = 0; i < plain; ++i)
                        out_time[i] = times[r + i] * time_scale_ + shift;
                }
                n += plain;
                r += plain;
                next_row_ += plain;
                continue;
            }
            const std::uint64_t row = next_row_++;
            faults_->offer(times[r] * time_scale_, lines_[r], row, accept);
            if (faults_->held() && faults_->held_row() == row)
                for (std::size_t c = 0; c < outputs; ++c) held_values_[c] = scratch_[c * chunk + r];
            ++r;
        }
        if (file_ended) {
            faults_->finish(accept);
            if (open_next_file())
                faults_->next_file(paths_[file_].string());
            else
                at_end_ = true;
        }
    }
    ctx.produce_all(n);
    if (at_end_ && queue_.empty()) ctx.finish_stream();
}

void CsvSource::finish(FinishContext& ctx) {
    if (paths_.size() > 1) ctx.report("files", static_cast<double>(paths_.size()));
    if (faults_) {
        const TimeFaultCounts& c = faults_->counts();
        if (c.total() > 0) {
            ctx.report("dropped_rows",
                       static_cast<double>(c.invalid + c.duplicate + c.wild + c.backward_dropped));
            ctx.report("time_invalid", static_cast<double>(c.invalid));
            ctx.report("time_duplicates", static_cast<double>(c.duplicate));
            ctx.report("time_wild", static_cast<double>(c.wild));
            ctx.report("time_backward_dropped", static_cast<double>(c.backward_dropped));
            ctx.report("clock_resets", static_cast<double>(c.resets));
            for (std::string& line : faults_->report_lines()) ctx.print(std::move(line));
        }
    }
    const std::uint64_t skipped =
        skipped_in_earlier_files_ + (reader_ ? reader_->skipped_rows() : 0);
    if (skipped > 0) ctx.report("skipped_rows", static_cast<double>(skipped));
}

} // namespace sensorflow::sources
