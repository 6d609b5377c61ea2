#include "csv_source.hpp"

#include <algorithm>
#include <cmath>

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
               "number is an error naming the file, line and column.")
        .outputs_named_by("columns", "the column's values")
        .param(ParamSpec::input_file("path", "the CSV file").require())
        .param(
            ParamSpec::any("columns", "columns to read: names from the header, or numbers from 1")
                .require())
        .param(ParamSpec::real("sample_rate_hz",
                               "sample rate, when there is no time column (nominal otherwise)")
                   .in_unit("Hz")
                   .above(0))
        .param(ParamSpec::string("time_column",
                                 "column holding each row's time; makes the streams irregular"))
        .param(ParamSpec::string("time_unit", "unit of the time column")
                   .default_to("s")
                   .one_of({"s", "ms", "us", "ns"}))
        .param(ParamSpec::string("bad_time", "what to do with a time that does not increase")
                   .default_to("error")
                   .one_of({"error", "drop"}))
        .param(ParamSpec::strings("units", "unit of each column, in the order of `columns`"))
        .param(ParamSpec::boolean("header", "the first line names the columns").default_to(true))
        .param(ParamSpec::string("delimiter", "field separator (one character)").default_to(","))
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
    path_ = p.string("path");
    const Value& cols = p.value("columns");
    if (!cols.is_array() || cols.as_array().empty())
        p.fail("columns", "must be a non-empty list of column names or numbers",
               "e.g. columns = [\"gyro_z\"]");
    for (const Value& c : cols.as_array()) {
        if (c.is_string())
            columns_.push_back(c.as_string());
        else if (c.is_integer() && c.as_integer() >= 1)
            columns_.push_back(std::to_string(c.as_integer()));
        else
            throw ConfigError("a column is a name or a number from 1, not " + c.to_toml(),
                              c.where());
    }
    const std::string delimiter = p.string("delimiter");
    if (delimiter.size() != 1) p.fail("delimiter", "must be exactly one character");
    format_.delimiter = delimiter[0];
    format_.header = p.boolean("header");
    format_.skip_rows = static_cast<std::size_t>(p.integer("skip_rows"));
    const std::string& missing = p.string("missing");
    format_.missing = missing == "error"      ? MissingValues::error
                      : missing == "skip_row" ? MissingValues::skip_row
                                              : MissingValues::keep_nan;
    has_time_ = p.has("time_column");
    time_scale_ = time_unit_scale(p.string("time_unit"));
    drop_bad_time_ = p.string("bad_time") == "drop";
    if (!has_time_ && !p.has("sample_rate_hz"))
        throw ConfigError("csv_source needs sample_rate_hz, or a time_column to take time from",
                          p.block_location(),
                          "add sample_rate_hz = 100 (say), or time_column = \"time_s\"");
    std::vector<std::string> units;
    if (p.has("units")) {
        units = p.strings("units");
        if (units.size() != columns_.size())
            p.fail("units", "has " + std::to_string(units.size()) + " entries for " +
                                std::to_string(columns_.size()) + " columns");
    }
    const std::vector<std::string> names = columns_;
    if (has_time_) columns_.push_back(p.string("time_column"));

    // Open now (also in a dry run: reading is harmless) so that a missing column is reported
    // before anything runs, at the `columns` parameter.
    try {
        open();
    } catch (const ConfigError& e) {
        throw ConfigError(e.what(), p.where("columns"));
    } catch (const DataError& e) {
        throw ConfigError(e.what(), p.where("path"));
    }

    double rate = p.has("sample_rate_hz") ? p.real("sample_rate_hz") : 0.0;
    double start_time = 0.0;
    if (has_time_) {
        // The first rows give the start time and, unless given, a nominal rate (the median step)
        // for display and for blocks that need one; the real times travel with the samples.
        CsvReader probe(path_, format_, {columns_.back()});
        std::vector<double> t(1024);
        std::vector<double*> target{t.data()};
        const std::size_t n = probe.read(t.size(), target);
        if (n > 0 && std::isfinite(t[0])) start_time = t[0] * time_scale_;
        std::vector<double> steps;
        for (std::size_t i = 1; i < n; ++i)
            if (t[i] > t[i - 1]) steps.push_back((t[i] - t[i - 1]) * time_scale_);
        if (steps.empty() && rate == 0.0)
            throw ConfigError(path_.string() + ": cannot tell a sample rate from the time column "
                                               "(fewer than two increasing times)",
                              p.where("time_column"), "give sample_rate_hz");
        std::nth_element(steps.begin(),
                         steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                         steps.end());
        if (rate == 0.0) rate = 1.0 / steps[steps.size() / 2];
    }
    for (std::size_t i = 0; i < ctx.output_count(); ++i) {
        StreamInfo& s = ctx.output(i);
        s.sample_rate_hz = rate;
        s.timing = has_time_ ? Timing::irregular : Timing::uniform;
        s.start_time_s = start_time;
        s.name = names[i];
        s.unit = units.empty() ? std::string() : units[i];
    }
    targets_.assign(columns_.size(), nullptr);
    time_scratch_.assign(ctx.chunk_size(), 0.0);
}

void CsvSource::open() {
    reader_ = std::make_unique<CsvReader>(path_, format_, columns_);
}

void CsvSource::process(ProcessContext& ctx) {
    const std::size_t outputs = columns_.size() - (has_time_ ? 1 : 0);
    const std::size_t room = ctx.out(0).size();
    for (std::size_t c = 0; c < outputs; ++c) targets_[c] = ctx.out(c).data();
    if (has_time_) {
        if (time_scratch_.size() < room) time_scratch_.resize(room);
        targets_.back() = time_scratch_.data();
    }
    const std::size_t raw = reader_->read(room, targets_, has_time_ ? &lines_ : nullptr);
    std::size_t rows = raw;
    if (has_time_) {
        // Times must increase; keep or drop each row accordingly, compacting in place.
        std::size_t kept = 0;
        for (std::size_t r = 0; r < rows; ++r) {
            const double t = time_scratch_[r] * time_scale_;
            if (!(t > last_time_)) {
                if (!drop_bad_time_)
                    throw DataError(path_.string() + ":" + std::to_string(lines_[r]) +
                                    ": column '" + columns_.back() + "': time " +
                                    detail::format_real(t) + " s does not increase (previous " +
                                    detail::format_real(last_time_) + " s)" +
                                    (std::isnan(t) ? "; the time cell is empty" : "") +
                                    "; set bad_time = \"drop\" to drop such rows");
                ++dropped_;
                continue;
            }
            last_time_ = t;
            for (std::size_t c = 0; c < outputs; ++c) ctx.out(c)[kept] = ctx.out(c)[r];
            for (std::size_t c = 0; c < outputs; ++c) ctx.out_time(c)[kept] = t;
            ++kept;
        }
        rows = kept;
    }
    ctx.produce_all(rows);
    if (raw < room) ctx.finish_stream(); // read() stops short only at the end of the file
}

void CsvSource::finish(FinishContext& ctx) {
    if (dropped_ > 0) ctx.report("dropped_rows", static_cast<double>(dropped_));
    if (reader_ && reader_->skipped_rows() > 0)
        ctx.report("skipped_rows", static_cast<double>(reader_->skipped_rows()));
}

} // namespace sensorflow::sources
