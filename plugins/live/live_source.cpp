#include "live_source.hpp"

#include <algorithm>
#include <cmath>

namespace sensorflow::live {

BlockSpec LiveSource::with_stream_parameters(BlockSpec spec) {
    return std::move(spec)
        .outputs_named_by("columns", "one field of the input")
        .variable_production()
        .param(ParamSpec::strings("columns", "the fields that become output streams").require())
        .param(ParamSpec::strings("fields",
                                  "every field of a line (csv) or value of a record (float32, "
                                  "float64), in order; default: the columns"))
        .param(ParamSpec::string("format",
                                 "csv: text lines; float32 / float64: little-endian binary "
                                 "records of one value per column")
                   .default_to("csv")
                   .one_of({"csv", "float32", "float64"}))
        .param(ParamSpec::real("sample_rate_hz",
                               "nominal rate, for blocks that need one (the samples carry "
                               "their own times)")
                   .in_unit("Hz")
                   .above(0)
                   .require())
        .param(ParamSpec::string("time_column",
                                 "the column holding each sample's time in seconds; without "
                                 "it, a sample's time is when it arrived (Unix time)"))
        .param(ParamSpec::string("sequence_column",
                                 "the column holding a sample counter: a jump ahead counts "
                                 "lost samples, a step back reordered ones (dropped)"))
        .param(ParamSpec::strings("units", "unit of each output column, in order"))
        .param(ParamSpec::string("delimiter", "field separator of csv lines").default_to(","))
        .param(ParamSpec::boolean("header", "the first line names the fields (skipped)")
                   .default_to(false))
        .param(ParamSpec::string("bad_input",
                                 "a line, record or message that does not decode: skip (count "
                                 "it, report it, go on) or error (stop the run, naming it)")
                   .default_to("skip")
                   .one_of({"skip", "error"}))
        .param(ParamSpec::real("idle_timeout_s",
                               "end the stream when no data came for this long (0: never)")
                   .in_unit("s")
                   .at_least(0)
                   .default_to(0.0))
        .param(ParamSpec::integer("max_samples", "end the stream after this many (0: no limit)")
                   .at_least(0)
                   .default_to(0));
}

void LiveSource::start(StartContext& ctx) {
    const Parameters& p = ctx.params();
    field_names_ = p.has("fields") ? p.strings("fields") : p.strings("columns");
    format_ = *parse_sample_format(p.string("format"));
    auto column = [&](const char* name) {
        if (!p.has(name)) return -1;
        const std::string wanted = p.string(name);
        const auto it = std::find(field_names_.begin(), field_names_.end(), wanted);
        if (it == field_names_.end()) {
            ctx.problem(ConfigError(std::string(name) + " '" + wanted + "' is not a field",
                                    p.where(name), "add it to fields"));
            return -1;
        }
        return static_cast<int>(it - field_names_.begin());
    };
    time_column_ = column("time_column");
    sequence_column_ = column("sequence_column");
    for (const std::string& name : p.strings("columns")) {
        const auto it = std::find(field_names_.begin(), field_names_.end(), name);
        if (it == field_names_.end())
            ctx.problem(ConfigError("column '" + name + "' is not one of the fields",
                                    p.where("columns"), "add it to fields"));
        else
            output_columns_.push_back(static_cast<std::size_t>(it - field_names_.begin()));
    }
    if (ctx.has_problems()) return;
    const std::string delimiter = p.string("delimiter");
    if (delimiter.size() != 1)
        ctx.problem(ConfigError("the delimiter is one character", p.where("delimiter")));
    delimiter_ = delimiter.empty() ? ',' : delimiter[0];
    skip_header_ = p.boolean("header");
    fail_on_bad_ = p.string("bad_input") == "error";
    idle_timeout_s_ = p.real("idle_timeout_s");
    max_samples_ = static_cast<std::uint64_t>(p.integer("max_samples"));
    std::vector<std::string> units;
    if (p.has("units")) {
        units = p.strings("units");
        if (units.size() != output_columns_.size())
            ctx.problem(ConfigError("units has " + std::to_string(units.size()) + " entries for " +
                                        std::to_string(output_columns_.size()) + " output columns",
                                    p.where("units")));
    }
    const double start = wall_clock_s();
    for (std::size_t k = 0; k < output_columns_.size(); ++k) {
        StreamInfo& s = ctx.output(k);
        s.name = field_names_[output_columns_[k]];
        s.unit = k < units.size() ? units[k] : std::string();
        s.sample_rate_hz = p.real("sample_rate_hz");
        s.timing = Timing::irregular;
        s.start_time_s = start; // until the first sample says (below)
        s.length.reset();
    }
    field_values_.assign(field_names_.size(), 0.0);
    if (ctx.has_problems() || ctx.dry_run()) return;
    open_input(p);
    opened_ = true;
    // A live stream starts at its first sample: wait for it, so that the stream's start time
    // is that sample's (a grid resample builds on it starts there, in any time base).
    const double waiting_since = wall_clock_s();
    while (queue_.empty() && !ended_ && failure_.empty()) {
        ended_ = !read_input(wait_slice_ms);
        if (ctx.stop_requested()) {
            note("stopped before the first sample");
            ended_ = true;
        } else if (idle_timeout_s_ > 0 && wall_clock_s() - waiting_since > idle_timeout_s_) {
            note("no data for " + std::to_string(idle_timeout_s_) + " s: the stream ended");
            ended_ = true;
        }
    }
    last_data_s_ = wall_clock_s();
    if (!queue_.empty())
        for (std::size_t k = 0; k < output_columns_.size(); ++k)
            ctx.output(k).start_time_s = queue_[output_columns_.size()];
}

void LiveSource::process(ProcessContext& ctx) {
    const std::size_t width = output_columns_.size() + 1;
    if (queue_head_ == queue_.size() && !failure_.empty()) throw DataError(failure_);
    if (queue_head_ == queue_.size() && !ended_) {
        ended_ = !read_input(wait_slice_ms);
        const double now = wall_clock_s();
        if (queue_head_ < queue_.size()) last_data_s_ = now;
        if (idle_timeout_s_ > 0 && now - last_data_s_ > idle_timeout_s_) {
            note("no data for " + std::to_string(idle_timeout_s_) + " s: the stream ended");
            ended_ = true;
        }
    }
    const std::size_t room = ctx.out(0).size();
    const std::size_t n = std::min(room, (queue_.size() - queue_head_) / width);
    for (std::size_t i = 0; i < n; ++i) {
        const double* row = queue_.data() + queue_head_ + i * width;
        for (std::size_t k = 0; k < width - 1; ++k) {
            ctx.out(k)[i] = row[k];
            ctx.out_time(k)[i] = row[width - 1];
        }
    }
    queue_head_ += n * width;
    if (queue_head_ == queue_.size()) {
        queue_.clear();
        queue_head_ = 0;
    }
    ctx.produce_all(n);
    if (ended_ && queue_.empty() && failure_.empty()) ctx.finish_stream();
}

void LiveSource::accept_bytes(std::string_view bytes) {
    if (format_ == SampleFormat::csv) {
        lines_.add(bytes);
        while (auto line = lines_.next()) accept_line(*line);
        return;
    }
    const std::size_t record = field_names_.size() * sample_size(format_);
    partial_record_.append(bytes);
    std::size_t at = 0;
    for (; at + record <= partial_record_.size(); at += record)
        accept_record(partial_record_.data() + at);
    partial_record_.erase(0, at);
}

void LiveSource::accept_message(std::string_view bytes) {
    ++messages_;
    if (format_ == SampleFormat::csv) {
        while (!bytes.empty()) {
            const auto end = bytes.find('\n');
            std::string_view line = bytes.substr(0, end);
            if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
            if (!line.empty()) accept_line(line);
            if (end == std::string_view::npos) break;
            bytes.remove_prefix(end + 1);
        }
        return;
    }
    const std::size_t record = field_names_.size() * sample_size(format_);
    if (bytes.empty() || bytes.size() % record != 0) {
        ++malformed_messages_;
        bad_input("message " + std::to_string(messages_) + " of " + input_name_ + ": " +
                  std::to_string(bytes.size()) + " bytes, not a whole number of " +
                  std::to_string(record) + "-byte records");
        return;
    }
    for (std::size_t at = 0; at < bytes.size(); at += record) accept_record(bytes.data() + at);
}

void LiveSource::end_of_stream() {
    if (auto last = lines_.rest()) accept_line(*last);
    if (!partial_record_.empty())
        bad_input(input_name_ + " ended inside a record (" +
                  std::to_string(partial_record_.size()) + " bytes left over)");
    partial_record_.clear();
}

void LiveSource::accept_line(std::string_view line) {
    if (!failure_.empty()) return;
    ++lines_read_;
    if (skip_header_ && lines_read_ == 1) return;
    if (line.empty()) return;
    const int problem = parse_fields(line, delimiter_, field_values_);
    if (problem != 0) {
        std::string shown(line.substr(0, 60));
        for (char& c : shown)
            if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
        bad_input(
            input_name_ + " line " + std::to_string(lines_read_) +
            (problem < 0
                 ? ": " + std::string("not ") + std::to_string(field_names_.size()) + " fields"
                 : ", field " + std::to_string(problem) + " (" +
                       field_names_[static_cast<std::size_t>(problem - 1)] + "): not a number") +
            ": '" + shown + "'");
        return;
    }
    accept_fields(wall_clock_s());
}

void LiveSource::accept_record(const char* record) {
    if (!failure_.empty()) return;
    for (std::size_t k = 0; k < field_names_.size(); ++k)
        field_values_[k] = binary_value(record, k, format_);
    accept_fields(wall_clock_s());
}

void LiveSource::accept_fields(double arrival) {
    if (max_samples_ > 0 && samples_ >= max_samples_) {
        ended_ = true;
        return;
    }
    if (sequence_column_ >= 0) {
        const double s = field_values_[static_cast<std::size_t>(sequence_column_)];
        if (!std::isfinite(s) || s < 0 || s != std::floor(s)) {
            bad_input(input_name_ + ": sequence number " + std::to_string(s) + " is not a counter");
            return;
        }
        const auto seq = static_cast<std::uint64_t>(s);
        if (have_sequence_ && seq < expected_sequence_) {
            // Too late for a stream already past it: dropped. Counted as reordered if it was
            // one of the missing, else as a repeat.
            if (missing_sequences_.erase(seq) > 0) {
                --lost_;
                ++reordered_;
            } else {
                ++repeated_;
            }
            return;
        }
        if (have_sequence_) {
            lost_ += seq - expected_sequence_;
            for (std::uint64_t m = expected_sequence_;
                 m < seq && missing_sequences_.size() < max_tracked_missing; ++m)
                missing_sequences_.insert(m);
            while (missing_sequences_.size() > 0 && seq - *missing_sequences_.begin() > 1000000)
                missing_sequences_.erase(missing_sequences_.begin()); // too old to come now
        }
        expected_sequence_ = seq + 1;
        have_sequence_ = true;
    }
    double t = arrival;
    if (time_column_ >= 0) {
        t = field_values_[static_cast<std::size_t>(time_column_)];
        if (!std::isfinite(t) || t <= last_time_) {
            bad_input(input_name_ + ": time " + std::to_string(t) +
                      " s does not come after the previous sample's");
            return;
        }
    } else if (t <= last_time_) {
        t = std::nextafter(last_time_, 1e300); // two samples read in one go
    }
    last_time_ = t;
    for (std::size_t c : output_columns_) queue_.push_back(field_values_[c]);
    queue_.push_back(t);
    ++samples_;
    if (max_samples_ > 0 && samples_ >= max_samples_) ended_ = true;
}

void LiveSource::bad_input(const std::string& what) {
    if (fail_on_bad_) {
        // The samples before it go out first; then the run stops (process()).
        if (failure_.empty()) failure_ = what;
        return;
    }
    ++bad_;
    if (first_bad_.size() < 5) first_bad_.push_back(what);
}

void LiveSource::finish(FinishContext& ctx) {
    if (!opened_) return;
    ctx.report("samples", static_cast<double>(samples_));
    ctx.report("bad_input", static_cast<double>(bad_));
    if (sequence_column_ >= 0) {
        ctx.report("lost_samples", static_cast<double>(lost_));
        ctx.report("reordered_samples", static_cast<double>(reordered_));
        ctx.report("repeated_samples", static_cast<double>(repeated_));
        if (lost_ > 0 || reordered_ > 0 || repeated_ > 0)
            ctx.print(input_name_ + ": " + std::to_string(lost_) + " samples lost, " +
                      std::to_string(reordered_) + " came out of order and " +
                      std::to_string(repeated_) + " twice (both dropped)");
    }
    for (const std::string& b : first_bad_) ctx.print("skipped: " + b);
    if (bad_ > first_bad_.size())
        ctx.print("skipped " + std::to_string(bad_ - first_bad_.size()) + " more");
    for (const std::string& n : notes_) ctx.print(n);
    report(ctx);
}

} // namespace sensorflow::live
