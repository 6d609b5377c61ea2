// Timestamp faults of a recorded time column, decided row by row: times that are not numbers,
// duplicates, steps backwards (a clock reset) and wild values (one corrupt time far ahead of its
// neighbours). A declared policy decides: stop with the place ("error"), drop the faulty rows
// ("drop"), or drop single bad rows and start a new segment at a clock reset ("split").
//
// Wild values need one row of look-ahead: a forward step longer than `suspect_steps` nominal
// periods is held until the next row shows whether it was a real gap (the next time is later
// still) or a corrupt value (the next time falls back between its neighbours). Nothing else is
// held, so memory is constant whatever the number of faults.
#pragma once

#include <sensorflow/sdk.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace sensorflow::sources {

enum class BadTimePolicy { error, drop, split };

/// What the rows' times became: counts per kind and the first few faults, with their lines.
struct TimeFaultCounts {
    std::uint64_t invalid = 0, duplicate = 0, backward_dropped = 0, wild = 0, resets = 0;
    std::vector<std::string> examples; ///< the first `max_examples` faults, one line each
    std::uint64_t total() const { return invalid + duplicate + backward_dropped + wild + resets; }
};

class TimeFaultFilter {
public:
    /// Where a row goes: its (possibly shifted) time, or a break marker (a missing sample between
    /// two segments) before it.
    struct Accepted {
        double time = 0.0;
        bool break_before = false; ///< emit a missing sample at break_time first
        double break_time = 0.0;
    };
    static constexpr std::size_t max_examples = 20;
    static constexpr double suspect_steps = 10.0;

    TimeFaultFilter(BadTimePolicy policy, double nominal_period_s, std::string file,
                    std::string column);

    /// Offers the next row (time in seconds, file line). Calls `accept(row_id, Accepted)` for
    /// every row that is emitted, in order: this one, or a held one (its row_id given back), or
    /// both. A held row's values must stay available to the caller until it is accepted or
    /// dropped (`held()` says whether one is held). Throws DataError under "error".
    template <class Accept>
    void offer(double time_s, std::uint64_t line, std::uint64_t row_id, Accept&& accept);
    /// End of the file: a held row was a real gap at the end.
    template <class Accept>
    void finish(Accept&& accept);

    /// The common case in bulk: how many of the rows with times `raw_s[i] * scale` (at most
    /// `count`) are accepted as they are, one after the other (no fault, nothing held); they are
    /// taken as accepted, the last at `last_line`. Their times are raw_s[i] * scale + shift().
    std::size_t accept_plain(const double* raw_s, std::size_t count, double scale,
                             const std::uint64_t* lines) {
        if (held_) return 0;
        const double limit = suspect_steps * period_;
        double last = last_;
        std::size_t i = 0;
        for (; i < count; ++i) {
            const double t = raw_s[i] * scale + shift_;
            if (!(t > last && t - last <= limit && std::isfinite(t))) break;
            last = t;
        }
        if (i > 0 && std::isfinite(last_) && !file_start_) { // a file's first row: offer()
            last_ = last;
            last_line_ = lines[i - 1];
            dropping_backward_ = false;
            return i;
        }
        return 0;
    }
    double shift() const { return shift_; }
    /// The rows to come are the next file of one recording: its first valid time starts a new
    /// segment, after a missing sample, as a clock reset does under "split" (not a fault).
    void next_file(std::string file) {
        file_ = std::move(file);
        file_start_ = std::isfinite(last_);
    }

    bool held() const { return held_; }
    std::uint64_t held_row() const { return held_row_; }
    const TimeFaultCounts& counts() const { return counts_; }
    /// One line per kind of fault met, then the examples.
    std::vector<std::string> report_lines() const;

private:
    enum class Verdict { accept, suspect, invalid, duplicate, backward };
    template <class Accept>
    void start_segment(double raw_s, std::uint64_t line, std::uint64_t row_id, Accept&& accept);
    Verdict classify(double t) const;
    void record(std::string what);
    [[noreturn]] void fail(std::uint64_t line, const std::string& what) const;
    std::string at(std::uint64_t line) const;

    BadTimePolicy policy_;
    double period_;
    std::string file_, column_;
    double last_ = -std::numeric_limits<double>::infinity(); // last accepted (shifted) time
    std::uint64_t last_line_ = 0;
    double shift_ = 0.0; // added to every time after a clock reset (split)
    bool held_ = false, dropping_backward_ = false, file_start_ = false;
    double held_time_ = 0.0;
    std::uint64_t held_line_ = 0, held_row_ = 0;
    TimeFaultCounts counts_;
};

template <class Accept>
void TimeFaultFilter::offer(double raw_s, std::uint64_t line, std::uint64_t row_id,
                            Accept&& accept) {
    const double t = raw_s + shift_;
    if (held_) {
        if (std::isfinite(t) && t > last_ && t < held_time_) {
            // The held time jumped ahead of both neighbours: a corrupt value, not a gap.
            if (policy_ == BadTimePolicy::error)
                fail(held_line_, "time " + detail::format_real(held_time_ - shift_) +
                                     " s jumps ahead of the rows around it (" +
                                     detail::format_real(last_ - shift_) + " s before, " +
                                     detail::format_real(raw_s) + " s at line " +
                                     std::to_string(line) + " after): a corrupt time?");
            ++counts_.wild;
            record(at(held_line_) + ": wild time " + detail::format_real(held_time_ - shift_) +
                   " s between " + detail::format_real(last_ - shift_) + " s and " +
                   detail::format_real(raw_s) + " s: row dropped");
            held_ = false;
        } else {
            // A real gap: the held row goes out first.
            held_ = false;
            last_ = held_time_;
            last_line_ = held_line_;
            accept(held_row_, Accepted{held_time_});
        }
    }
    if (file_start_ && std::isfinite(raw_s)) {
        file_start_ = false;
        dropping_backward_ = false;
        start_segment(raw_s, line, row_id, accept);
        return;
    }
    switch (classify(t)) {
    case Verdict::accept:
        dropping_backward_ = false;
        last_ = t;
        last_line_ = line;
        accept(row_id, Accepted{t});
        return;
    case Verdict::suspect:
        dropping_backward_ = false;
        held_ = true;
        held_time_ = t;
        held_line_ = line;
        held_row_ = row_id;
        return;
    case Verdict::invalid:
        if (policy_ == BadTimePolicy::error)
            fail(line, std::string("time is ") +
                           (std::isnan(raw_s) ? "empty or not a number" : "infinite"));
        ++counts_.invalid;
        record(at(line) + ": time " + detail::format_real(raw_s) + ": row dropped");
        return;
    case Verdict::duplicate:
        if (policy_ == BadTimePolicy::error)
            fail(line, "time " + detail::format_real(raw_s) + " s repeats the previous row's");
        ++counts_.duplicate;
        record(at(line) + ": duplicate time " + detail::format_real(raw_s) + " s: row dropped");
        return;
    case Verdict::backward:
        if (policy_ == BadTimePolicy::error)
            fail(line, "time " + detail::format_real(raw_s) +
                           " s goes back from the previous row's " +
                           detail::format_real(last_ - shift_) + " s (line " +
                           std::to_string(last_line_) + ")");
        if (policy_ == BadTimePolicy::drop) {
            ++counts_.backward_dropped;
            if (!dropping_backward_)
                record(at(line) + ": time " + detail::format_real(raw_s) + " s goes back from " +
                       detail::format_real(last_ - shift_) +
                       " s: dropped, with every row until the times pass it again");
            dropping_backward_ = true;
            return;
        }
        // split: a clock reset.
        ++counts_.resets;
        record(at(line) + ": clock reset from " + detail::format_real(last_ - shift_) + " s to " +
               detail::format_real(raw_s) + " s: new segment, its times shifted by " +
               detail::format_real(last_ + 2 * period_ - raw_s) + " s after a missing sample");
        start_segment(raw_s, line, row_id, accept);
        return;
    }
}

// A new segment continues after a missing sample that marks the break, so recursive filters
// restart there and no time is invented beyond it.
template <class Accept>
void TimeFaultFilter::start_segment(double raw_s, std::uint64_t line, std::uint64_t row_id,
                                    Accept&& accept) {
    const double break_time = last_ + period_;
    shift_ = break_time + period_ - raw_s;
    last_ = raw_s + shift_;
    last_line_ = line;
    accept(row_id, Accepted{last_, true, break_time});
}

template <class Accept>
void TimeFaultFilter::finish(Accept&& accept) {
    if (!held_) return;
    held_ = false;
    last_ = held_time_;
    accept(held_row_, Accepted{held_time_});
}

} // namespace sensorflow::sources
